# Camera model: intrinsics, distortion, projection, view volume, sensor presets.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX "(camera_file|workcell_digest|calibration_digest)\\.cpp$")
vigil_add_library(vigil_camera SOURCES ${srcs} DEPS vigil_geometry)
# Camera description files (a recording's camera.yaml) and the workcell and calibration digests,
# for the firmware and the gateway.
vigil_add_library(vigil_camera_file SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/camera_file.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/workcell_digest.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/calibration_digest.cpp
                  DEPS vigil_camera vigil_config vigil_wire)
