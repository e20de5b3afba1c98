foreach(part completion fusion ssm service)
  vigil_optional_subdirectory(${part})
endforeach()
