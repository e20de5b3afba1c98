# Board descriptions (boards/<board>/board.yaml): backend, ring buffers, CPU affinity, datagram
# size and the pipeline's fixed capacities per camera type.
vigil_add_library(vigil_hal_board SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/board_config.cpp
                  DEPS vigil_config vigil_camera vigil_pipeline)
