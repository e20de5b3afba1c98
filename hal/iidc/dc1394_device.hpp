#pragma once
// The real IidcDevice: libdc1394 2.x (juju FireWire backend on Linux, also USB IIDC cameras).
// Needs a camera and /dev/fw* access; nothing of it runs in this repository's tests except
// open_dc1394_device on a machine without cameras (see hal/iidc/README.md).
#include <memory>
#include <string>

#include "hal/iidc/iidc_device.hpp"

namespace vigil::hal {

// dc1394_new. nullptr + `error` when the library finds no usable platform backend.
std::unique_ptr<IidcDevice> open_dc1394_device(std::string& error);

}  // namespace vigil::hal
