// Names of transport statuses (logs).
#include "hal/can/can_transport.hpp"

namespace vigil::hal {

std::string_view to_string(CanStatus s) {
  switch (s) {
    case CanStatus::kOk:
      return "ok";
    case CanStatus::kWouldBlock:
      return "would_block";
    case CanStatus::kClosed:
      return "closed";
    case CanStatus::kError:
      return "error";
  }
  return "unknown";
}

}  // namespace vigil::hal
