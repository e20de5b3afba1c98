vigil_module_tests(camera DEPS vigil_camera vigil_camera_file ORACLE_DEPS ${OpenCV_LIBS})
