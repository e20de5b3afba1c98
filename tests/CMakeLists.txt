# Tests mirror the source tree.
add_subdirectory(shared)
add_subdirectory(hal)
add_subdirectory(firmware)
vigil_optional_subdirectory(toolchain/report)  # the HTML run report (Python, host)
if(VIGIL_HOST_TOOLS)
  add_subdirectory(gateway)
  vigil_optional_subdirectory(paper)  # the paper's experiments (issue 5): vigil-paper
endif()
