vigil_module_tests(pipeline DEPS vigil_pipeline vigil_sim ORACLE_DEPS ${OpenCV_LIBS} BENCH_DEPS Qhull::qhull_r fcl)
