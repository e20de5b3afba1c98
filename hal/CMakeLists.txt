# Hardware access. sim/ is the simulated workcell: the mocked HAL's world.
add_subdirectory(sim)
