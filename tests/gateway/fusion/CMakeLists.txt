vigil_module_tests(gateway_fusion DEPS vigil_gateway_fusion vigil_sim ORACLE_DEPS fcl Qhull::qhull_r)
