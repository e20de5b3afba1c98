# YAML reading with errors that name file, line, key and reason.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vigil_add_library(vigil_config SOURCES ${srcs} DEPS yaml-cpp Eigen3::Eigen)
