# Code common to camera (firmware/) and gateway (gateway/): one body of step code for both sides.
add_subdirectory(config)
add_subdirectory(timing)
add_subdirectory(geometry)
add_subdirectory(camera)
add_subdirectory(robot)
add_subdirectory(wire)
add_subdirectory(pipeline)
# controller/: the CAN message set (DBC) with end-to-end protection, for gateway and controller.
vigil_optional_subdirectory(controller)
