vigil_module_tests(sim DEPS vigil_sim ORACLE_DEPS ${OpenCV_LIBS})
