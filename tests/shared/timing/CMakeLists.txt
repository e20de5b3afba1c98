vigil_module_tests(timing DEPS vigil_timing)
