foreach(part completion fusion ssm web service)
  vigil_optional_subdirectory(${part})
endforeach()
