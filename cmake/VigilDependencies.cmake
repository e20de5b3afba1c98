# All dependencies come from Debian packages (toolchain/setup-debian.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)

find_package(yaml-cpp QUIET)
if(NOT TARGET yaml-cpp)
  # Cross build: libyaml-cpp-dev:arm64 cannot be co-installed with the host one, so the toolchain
  # file points at the arm64 runtime library and the (arch-independent) host headers.
  if(NOT VIGIL_YAML_CPP_LIBRARY)
    message(FATAL_ERROR "yaml-cpp not found (install libyaml-cpp-dev)")
  endif()
  add_library(yaml-cpp UNKNOWN IMPORTED)
  set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION "${VIGIL_YAML_CPP_LIBRARY}")
endif()

find_package(urdfdom REQUIRED)
add_library(vigil_urdfdom INTERFACE)
target_include_directories(vigil_urdfdom SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(vigil_urdfdom INTERFACE ${urdfdom_LIBRARIES})

if(VIGIL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# Host-only: independent oracles for tests (FCL, qhull, OpenCV) and benchmark references.
if(VIGIL_HOST_TOOLS)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
  find_package(fcl REQUIRED)
  find_package(Qhull REQUIRED)
endif()
if(VIGIL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
