# Speed and separation monitoring (ISO/TS 15066): protective distance, speed limit, arm extension.
vigil_add_library(vigil_gateway_ssm
                  SOURCES ssm_parameters.cpp speed_limit.cpp arm_extension.cpp
                  DEPS vigil_config vigil_robot)
