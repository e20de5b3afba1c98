#pragma once
// The canonical numbers of the digests a camera sends in its status (PROTOCOL.md 5.5.1, 5.5.2):
// every value v as q(v) = llround(v * 1e6), an i64 little-endian two's complement, so that the
// same file read on two machines gives the same bytes.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vigil::cam::digest {

// Round half away from zero to a multiple of 1e-6 (metres to µm, rotation entries to 1e-6).
inline std::int64_t quantised(double v) {
  return std::llround(v * 1e6);
}

inline void put_u64(std::vector<std::byte>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    out.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xFFu));
}
inline void put_i64(std::vector<std::byte>& out, std::int64_t v) {
  put_u64(out, static_cast<std::uint64_t>(v));  // two's complement, little-endian
}
inline void put_q(std::vector<std::byte>& out, double v) {
  put_i64(out, quantised(v));
}

}  // namespace vigil::cam::digest
