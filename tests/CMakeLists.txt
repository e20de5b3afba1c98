# Tests mirror the source tree.
add_subdirectory(shared)
add_subdirectory(hal)
add_subdirectory(firmware)
