#pragma once
// One entry point over all payload layouts: validate_payload() checks a payload of any type
// against its layout and the receiver's capacities without copying anything (the receiver calls
// it before accepting a message). It runs the very decoder code the decode_* functions run.
#include <cstddef>
#include <span>

#include "shared/wire/error.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload_common.hpp"
#include "shared/wire/payload_control.hpp"
#include "shared/wire/payload_image.hpp"
#include "shared/wire/payload_objects.hpp"
#include "shared/wire/payload_status.hpp"
#include "shared/wire/payload_thresholds.hpp"

namespace vigil::wire {

// O(payload size), no heap. kUnknownType for types this version does not define.
Error validate_payload(PayloadType type, std::span<const std::byte> payload, const Limits& limits);

}  // namespace vigil::wire
