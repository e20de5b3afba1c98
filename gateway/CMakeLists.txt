# The master: completion of each camera's steps, fusion and distance, speed and separation
# monitoring, the controller link, and the vigil-gateway service. Each capability is a folder.
foreach(part completion fusion ssm service)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
