# Camera model: intrinsics, distortion, projection, view volume, sensor presets.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vigil_add_library(vigil_camera SOURCES ${srcs} DEPS vigil_geometry)
