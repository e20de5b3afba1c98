# Robot model: fixed-size kinematics (firmware and gateway) and the URDF loader (host set-up).
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER srcs EXCLUDE REGEX "urdf_loader\\.cpp$")
vigil_add_library(vigil_robot SOURCES ${srcs} DEPS vigil_geometry)
set(urdf_srcs)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/urdf_loader.cpp)
  set(urdf_srcs ${CMAKE_CURRENT_SOURCE_DIR}/urdf_loader.cpp)
endif()
vigil_add_library(vigil_robot_urdf SOURCES ${urdf_srcs} DEPS vigil_robot vigil_config vigil_urdfdom)
