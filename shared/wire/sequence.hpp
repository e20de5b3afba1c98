#pragma once
// Sequence-number arithmetic modulo 2^32 (serial number arithmetic, RFC 1982): b is newer than a
// when (b - a) mod 2^32 lies in [1, 2^31 - 1]. A distance of exactly 2^31 counts as older, so
// that every pair has one answer and a counter far in the past is never taken as new.
#include <cstdint>

namespace vigil::wire {

// Signed distance from `from` to `to`: > 0 when `to` is newer, in [-2^31, 2^31 - 1].
constexpr std::int64_t sequence_delta(std::uint32_t from, std::uint32_t to) {
  const std::uint32_t d = to - from;
  return d < 0x80000000u ? std::int64_t{d} : std::int64_t{d} - (std::int64_t{1} << 32);
}
constexpr bool sequence_newer(std::uint32_t to, std::uint32_t than) {
  return sequence_delta(than, to) > 0;
}
static_assert(sequence_delta(0xFFFFFFFFu, 0u) == 1 && sequence_delta(0u, 0xFFFFFFFFu) == -1);
static_assert(sequence_delta(0u, 0x80000000u) == -(std::int64_t{1} << 31));

}  // namespace vigil::wire
