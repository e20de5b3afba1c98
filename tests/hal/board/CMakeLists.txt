# Unit tests of the board loader (with the bad_boards/ fixtures); the oracle test checks the
# sim-host capacities against the demo scenario's ground truth and the real segmentation.
vigil_module_tests(board DEPS vigil_hal_board ORACLE_DEPS vigil_pipeline vigil_sim)
