# The robot-controller link's message set (vigil.dbc, CONTROLLER_LINK.md): classic CAN frames
# with end-to-end protection (data id, alive counter, CRC-8), codecs and receive-side checkers.
# Used by the gateway and by the controller simulator. No heap, no Linux headers.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vigil_add_library(vigil_controller SOURCES ${srcs})
