# Warnings for our own targets only; third-party headers come in as SYSTEM includes.
add_library(vigil_warnings INTERFACE)
target_compile_options(vigil_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion -Werror=return-type)
if(VIGIL_WERROR)
  target_compile_options(vigil_warnings INTERFACE -Werror)
endif()

# vigil_add_library(name SOURCES ... DEPS ...): a project library with warnings on and the
# repository root as include root (so includes read "shared/geometry/hull3d.hpp").
function(vigil_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_SOURCES)  # header-only capability
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE vigil_warnings)
endfunction()

# vigil_add_test(name SOURCES ... DEPS ...): a GTest executable registered with CTest.
function(vigil_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main vigil_warnings)
  target_compile_definitions(${name} PRIVATE VIGIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# vigil_add_benchmark(name SOURCES ... DEPS ...): a Google Benchmark executable (not a test).
function(vigil_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark vigil_warnings)
  target_compile_definitions(${name} PRIVATE VIGIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# vigil_module_tests(module DEPS ... [ORACLE_DEPS ...]): the tests of one source folder, found by
# name in the current tests/ folder: test_*.cpp run everywhere (also on aarch64 under qemu);
# oracle_*.cpp compare against independent host libraries (FCL, qhull, OpenCV) and are host-only;
# bench_*.cpp each become a Google Benchmark executable (host-only).
function(vigil_module_tests module)
  cmake_parse_arguments(ARG "" "" "DEPS;ORACLE_DEPS;BENCH_DEPS" ${ARGN})
  file(GLOB unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  file(GLOB oracle CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/oracle_*.cpp)
  file(GLOB bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
  if(unit)
    vigil_add_test(${module}_tests SOURCES ${unit} DEPS ${ARG_DEPS} LABELS unit)
  endif()
  if(oracle AND VIGIL_HOST_TOOLS)
    vigil_add_test(${module}_oracle_tests SOURCES ${oracle} DEPS ${ARG_DEPS} ${ARG_ORACLE_DEPS}
                   LABELS oracle)
  endif()
  if(VIGIL_BUILD_BENCHMARKS AND VIGIL_HOST_TOOLS)
    foreach(src ${bench})
      get_filename_component(stem ${src} NAME_WE)
      vigil_add_benchmark(${module}_${stem} SOURCES ${src}
                          DEPS ${ARG_DEPS} ${ARG_ORACLE_DEPS} ${ARG_BENCH_DEPS})
    endforeach()
  endif()
endfunction()

# vigil_optional_subdirectory(dir): add a capability folder when it has a CMakeLists.txt, unless
# its path (relative to the repository, without a leading tests/) is in VIGIL_SKIP_PARTS, which
# lets a developer build without a part that is being rewritten.
set(VIGIL_SKIP_PARTS "" CACHE STRING "folders to leave out of the build, e.g. hal/can;gateway/fusion")
function(vigil_optional_subdirectory dir)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
  string(REGEX REPLACE "^tests/" "" rel "${rel}")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT rel IN_LIST VIGIL_SKIP_PARTS)
    add_subdirectory(${dir})
  endif()
endfunction()
