vigil_module_tests(fusion DEPS vigil_gateway_fusion vigil_sim ORACLE_DEPS fcl Qhull::qhull_r)
