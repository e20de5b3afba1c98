#pragma once
// Outcome codes of the wire codec. Encoders and decoders return codes and never throw: they run
// on the camera's and the gateway's hot paths (libcanard style).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace vigil::wire {

enum class Error : std::uint8_t {
  kOk = 0,
  kNoSpace,          // encoder: the caller's output buffer is too small
  kBadArgument,      // encoder: inconsistent or out-of-range input (nothing is written then)
  kTruncated,        // decoder: fewer bytes than the layout needs
  kTrailingBytes,    // decoder: more bytes than the layout accounts for
  kBadMagic,         // not a Vigil message / datagram
  kBadVersion,       // protocol version this receiver does not speak
  kReservedNonZero,  // a reserved field or an undefined flag bit is set
  kBadCrc,           // CRC-32C mismatch
  kBadValue,         // a field outside its documented range (NaN, index >= count, level > 5...)
  kCapacity,         // a count above the receiver's fixed capacity
  kUnknownType,      // payload type not defined by this protocol version
};

std::string_view to_string(Error e);

// A value and an error code; value is meaningful only when ok().
template <typename T>
struct Result {
  T value{};
  Error error = Error::kOk;
  bool ok() const { return error == Error::kOk; }
};

}  // namespace vigil::wire
