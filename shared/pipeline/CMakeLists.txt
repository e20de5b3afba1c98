# Per-image pipeline steps (A.a segmentation, A.b labelling, ...), run by the camera and, for low
# processing levels, by the gateway. Allocation-free per frame, independent of the HAL.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vigil_add_library(vigil_pipeline SOURCES ${srcs} DEPS vigil_geometry vigil_camera vigil_robot vigil_wire vigil_timing)
