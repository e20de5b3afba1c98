# The robot-controller link's transports (one CanTransport interface): SocketCAN raw sockets
# (also over a socketpair carrying struct can_frame), SLCAN (Lawicel ASCII) over a serial tty,
# and a candump-format log of all traffic.
vigil_add_library(vigil_hal_can
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/can_transport.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/socketcan_transport.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/slcan_codec.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/slcan_transport.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/candump_log.cpp
                  DEPS vigil_controller)
