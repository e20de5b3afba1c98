vigil_module_tests(config DEPS vigil_config)
