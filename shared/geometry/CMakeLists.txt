# Geometry core: polytopes, hulls, clipping, GJK distance. Allocation-free.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vigil_add_library(vigil_geometry SOURCES ${srcs} DEPS Eigen3::Eigen PkgConfig::CCD)
