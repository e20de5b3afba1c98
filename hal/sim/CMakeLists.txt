# The simulated workcell: scenario, rendering of PMD and colour frames, ground truth, recording.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX "(vigil_sim_main|sim_frame_source)\\.cpp$")
vigil_add_library(vigil_sim SOURCES ${srcs}
                  DEPS vigil_camera vigil_camera_file vigil_robot vigil_robot_urdf vigil_config
                       vigil_geometry)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vigil_sim_main.cpp)
  add_executable(vigil-sim vigil_sim_main.cpp)
  target_link_libraries(vigil-sim PRIVATE vigil_sim vigil_warnings)
endif()
# The simulator as a HAL frame source (the "sim" backend of the camera firmware).
vigil_add_library(vigil_hal_simsource SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_frame_source.cpp
                  DEPS vigil_sim vigil_hal_posix)
# controller/: vigil-robot-sim, the simulated 6-axis robot controller on the CAN/SLCAN link.
vigil_optional_subdirectory(controller)
# hil/: the hardware-in-the-loop runner vigil-hil and the world bus (vigil_hil_bus).
vigil_optional_subdirectory(hil)
