vigil_module_tests(camera DEPS vigil_camera ORACLE_DEPS ${OpenCV_LIBS})
