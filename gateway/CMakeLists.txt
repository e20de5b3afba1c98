# The master: completion of each camera's steps, fusion and distance, speed and separation
# monitoring, the controller link, and the vigil-gateway service. Each capability is a folder.
# VIGIL_GATEWAY_PARTS narrows the build to some parts (development of one part at a time).
set(VIGIL_GATEWAY_PARTS "completion;fusion;ssm;service" CACHE STRING "gateway parts to build")
foreach(part ${VIGIL_GATEWAY_PARTS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
