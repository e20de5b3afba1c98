# Tests mirror the source tree.
add_subdirectory(shared)
add_subdirectory(hal)
add_subdirectory(firmware)
if(VIGIL_HOST_TOOLS)
  add_subdirectory(gateway)
endif()
