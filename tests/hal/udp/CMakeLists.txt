vigil_module_tests(hal_udp DEPS vigil_hal_udp)
