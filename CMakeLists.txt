cmake_minimum_required(VERSION 3.25)
project(vigil VERSION 0.1.0 LANGUAGES C CXX)

# Vigil: distributed smart-camera surveillance of a robot workcell (see README.md).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VIGIL_BUILD_TESTS "Build unit tests" ON)
option(VIGIL_BUILD_BENCHMARKS "Build benchmarks (need FCL, qhull, OpenCV, Google Benchmark)" ON)
option(VIGIL_HOST_TOOLS "Build host-only parts: oracles, apps that need OpenCV" ON)
option(VIGIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(cmake/VigilWarnings.cmake)
include(cmake/VigilDependencies.cmake)

if(VIGIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VIGIL_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Data flow of ARCHITECTURE.md: shared/ (step code common to camera and gateway), hal/ (hardware
# access; the simulated workcell), firmware/ (camera app), gateway/ (master).
add_subdirectory(shared)
add_subdirectory(hal)
add_subdirectory(firmware)
if(VIGIL_HOST_TOOLS)
  add_subdirectory(gateway)
endif()

if(VIGIL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
