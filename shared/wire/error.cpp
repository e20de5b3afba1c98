#include "shared/wire/error.hpp"

namespace vigil::wire {

std::string_view to_string(Error e) {
  switch (e) {
    case Error::kOk:
      return "ok";
    case Error::kNoSpace:
      return "output buffer too small";
    case Error::kBadArgument:
      return "bad argument";
    case Error::kTruncated:
      return "truncated";
    case Error::kTrailingBytes:
      return "trailing bytes";
    case Error::kBadMagic:
      return "bad magic";
    case Error::kBadVersion:
      return "unsupported protocol version";
    case Error::kReservedNonZero:
      return "reserved field or undefined flag set";
    case Error::kBadCrc:
      return "CRC mismatch";
    case Error::kBadValue:
      return "field out of range";
    case Error::kCapacity:
      return "count above capacity";
    case Error::kUnknownType:
      return "unknown payload type";
  }
  return "unknown error";
}

}  // namespace vigil::wire
