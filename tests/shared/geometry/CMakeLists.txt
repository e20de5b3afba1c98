vigil_module_tests(geometry DEPS vigil_geometry ORACLE_DEPS fcl Qhull::qhull_r Qhull::qhullcpp ${OpenCV_LIBS})
