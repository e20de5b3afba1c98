add_subdirectory(config)
add_subdirectory(geometry)
add_subdirectory(camera)
add_subdirectory(robot)
