# The camera application: the per-camera cycle (capture -> pipeline -> wire) and vigil-cam.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/camera_app/*.cpp)
list(FILTER app_srcs EXCLUDE REGEX "vigil_cam_main\\.cpp$")
vigil_add_library(vigil_firmware SOURCES ${app_srcs} DEPS vigil_pipeline vigil_wire vigil_timing)
target_link_libraries(vigil_firmware PUBLIC vigil_hal_board vigil_hal_posix vigil_hal_udp vigil_hal_simsource vigil_hil_bus
                                            vigil_hal_replay vigil_camera_file vigil_robot_urdf
                                            vigil_config)
add_executable(vigil-cam camera_app/vigil_cam_main.cpp)
target_link_libraries(vigil-cam PRIVATE vigil_firmware vigil_warnings)
