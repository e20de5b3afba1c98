# The vigil-gateway service: configuration, camera intake, fail-safe state, the cycle.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX "vigil_gateway_main\\.cpp$")
vigil_add_library(vigil_gateway_service SOURCES ${srcs}
                  DEPS vigil_gateway_ssm vigil_camera_file vigil_hal_board vigil_hal_udp vigil_wire
                       vigil_pipeline vigil_config)
