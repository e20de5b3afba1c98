# oracle_dbc.cpp runs dbc_reference.py (an independent DBC reader and CRC-8) with Debian's
# python3: host only.
vigil_module_tests(controller DEPS vigil_controller)
