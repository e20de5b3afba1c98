# The master: completion of each camera's steps, fusion and distance, speed and separation
# monitoring, and the vigil-gateway service (its controller link). Each capability is a folder.
foreach(part completion fusion ssm web service)
  vigil_optional_subdirectory(${part})
endforeach()
