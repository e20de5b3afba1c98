# The simulated workcell: scenario, rendering of PMD and colour frames, ground truth, recording.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX "vigil_sim_main\\.cpp$")
vigil_add_library(vigil_sim SOURCES ${srcs}
                  DEPS vigil_camera vigil_robot vigil_robot_urdf vigil_config vigil_geometry)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vigil_sim_main.cpp)
  add_executable(vigil-sim vigil_sim_main.cpp)
  target_link_libraries(vigil-sim PRIVATE vigil_sim vigil_warnings)
endif()
