# vigil-robot-sim: a simulated 6-axis robot controller on the controller link. The cycle logic
# (RobotController: no I/O, time passed in) and its real-time loop (RobotSimLoop: a transport
# and a hal::Clock) are the library vigil_robot_sim; the executable adds arguments and the log.
vigil_add_library(vigil_robot_sim
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/joint_trajectory.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/robot_controller.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/robot_sim_loop.cpp
                  DEPS vigil_controller vigil_hal_can vigil_sim)
add_executable(vigil-robot-sim ${CMAKE_CURRENT_SOURCE_DIR}/vigil_robot_sim_main.cpp)
target_link_libraries(vigil-robot-sim PRIVATE vigil_robot_sim vigil_hal_can vigil_hal_posix vigil_hil_bus
                                              vigil_warnings)
