# Recordings (hal/sim/RECORDING.md) as a HAL frame source: PGM and .npy frame files read into a
# ring allocated at open, paced like a live camera.
vigil_add_library(vigil_hal_replay
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame_files.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/replay_frame_source.cpp
                  DEPS vigil_camera_file vigil_hal_posix)
