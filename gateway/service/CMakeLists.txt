# The vigil-gateway service: configuration, camera intake, fail-safe state, the cycle.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX "vigil_gateway_main\\.cpp$")
vigil_add_library(vigil_gateway_service SOURCES ${srcs}
                  DEPS vigil_gateway_ssm vigil_gateway_completion vigil_gateway_fusion vigil_controller
                       vigil_hal_can vigil_robot_urdf vigil_camera_file vigil_hal_board vigil_hal_udp vigil_wire
                       vigil_pipeline vigil_config vigil_timing)
find_package(spdlog REQUIRED)
add_executable(vigil-gateway vigil_gateway_main.cpp)
target_link_libraries(vigil-gateway PRIVATE vigil_gateway_service vigil_gateway_web vigil_hal_posix
                                            spdlog::spdlog vigil_warnings)
