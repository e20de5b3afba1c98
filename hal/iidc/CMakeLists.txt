# IIDC (FireWire / USB3 IIDC) colour camera backend over libdc1394. Built whenever pkg-config
# finds libdc1394-2 for the target (Debian: libdc1394-dev, libdc1394-dev:arm64 for the cross
# build); otherwise skipped, and boards that name the iidc backend cannot be built.
pkg_check_modules(DC1394 QUIET IMPORTED_TARGET libdc1394-2)
if(NOT DC1394_FOUND)
  message(STATUS "libdc1394-2 not found: hal/iidc (FireWire colour cameras) not built")
  return()
endif()
vigil_add_library(vigil_hal_iidc SOURCES iidc_config.cpp iidc_frame_source.cpp iidc_modes.cpp
                  dc1394_device.cpp DEPS PkgConfig::DC1394 vigil_config)
add_executable(vigil-iidc-probe vigil_iidc_probe.cpp)
target_link_libraries(vigil-iidc-probe PRIVATE vigil_hal_iidc vigil_warnings)
