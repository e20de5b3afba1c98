vigil_module_tests(posix DEPS vigil_hal_posix)
