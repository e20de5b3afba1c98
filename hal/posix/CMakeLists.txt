# The POSIX host platform of the HAL: CLOCK_MONOTONIC and manual clocks, and the ring and pacing
# of frame sources that fill their frames in software (simulator, replay); the lockstep clock of
# simulated runs (shared-memory file + futex).
vigil_add_library(vigil_hal_posix
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/monotonic_clock.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/manual_clock.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/frame_ring.cpp
                          ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_clock.cpp)
