# hal/sim/hil/: the hardware-in-the-loop runner vigil-hil and the world bus that joins the real
# processes of a run to one simulated world (vigil_hil_bus: linked by vigil-cam and
# vigil-robot-sim for their --world-bus option).
vigil_add_library(vigil_hil_bus
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/world_bus.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/world_bus_source.cpp
                  DEPS vigil_hal_simsource)
file(GLOB runner_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cpp)
vigil_add_library(vigil_hil SOURCES ${runner_srcs} DEPS vigil_hil_bus vigil_sim vigil_config)
add_executable(vigil-hil ${CMAKE_CURRENT_SOURCE_DIR}/vigil_hil_main.cpp)
target_link_libraries(vigil-hil PRIVATE vigil_hil vigil_warnings util)
target_compile_definitions(vigil-hil PRIVATE VIGIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
