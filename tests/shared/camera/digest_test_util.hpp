#pragma once
// Reading the canonical bytes of the status digests (PROTOCOL.md 5.5.1, 5.5.2) in tests.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vigil::cam::test {

// The little-endian i64 at byte `at`.
inline std::int64_t i64_at(const std::vector<std::byte>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | std::to_integer<std::uint64_t>(b[at + static_cast<std::size_t>(i)]);
  return static_cast<std::int64_t>(v);
}

}  // namespace vigil::cam::test
