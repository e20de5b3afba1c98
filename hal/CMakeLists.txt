# Hardware access. sim/ is the simulated workcell: the mocked HAL's world.
add_subdirectory(sim)
# udp/: camera network transport. iidc/: FireWire colour cameras (only with libdc1394).
add_subdirectory(udp)
add_subdirectory(iidc)
# posix/: clocks and the software frame ring. board/: board descriptions. replay/: recordings as
# a frame source.
add_subdirectory(posix)
add_subdirectory(board)
add_subdirectory(replay)
# can/: the robot-controller link (SocketCAN raw, SLCAN over a serial tty, candump log).
vigil_optional_subdirectory(can)
