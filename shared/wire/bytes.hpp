#pragma once
// Little-endian loads and stores on byte spans: the only way wire bytes become values here (no
// reinterpret_cast of structs), so the layout depends on neither compiler nor CPU. ByteWriter and
// ByteReader are bounds-checked cursors with a sticky failure flag: after the first overrun every
// further call is a no-op, and ok() reports it once at the end.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>

namespace vigil::wire {

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559, "IEEE-754 binary32");
static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559, "IEEE-754 binary64");

inline void store_u8(std::byte* p, std::uint8_t v) {
  p[0] = static_cast<std::byte>(v);
}
inline void store_u16(std::byte* p, std::uint16_t v) {
  p[0] = static_cast<std::byte>(v & 0xFFu);
  p[1] = static_cast<std::byte>(v >> 8);
}
inline void store_u32(std::byte* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
inline void store_u64(std::byte* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
inline void store_f32(std::byte* p, float v) {
  store_u32(p, std::bit_cast<std::uint32_t>(v));
}
inline void store_f64(std::byte* p, double v) {
  store_u64(p, std::bit_cast<std::uint64_t>(v));
}

inline std::uint8_t load_u8(const std::byte* p) {
  return std::to_integer<std::uint8_t>(p[0]);
}
inline std::uint16_t load_u16(const std::byte* p) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(p[0]) |
                                    (std::to_integer<unsigned>(p[1]) << 8));
}
inline std::uint32_t load_u32(const std::byte* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
    v = (v << 8) | std::to_integer<std::uint32_t>(p[i]);
  return v;
}
inline std::uint64_t load_u64(const std::byte* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | std::to_integer<std::uint64_t>(p[i]);
  return v;
}
inline float load_f32(const std::byte* p) {
  return std::bit_cast<float>(load_u32(p));
}
inline double load_f64(const std::byte* p) {
  return std::bit_cast<double>(load_u64(p));
}

class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::byte> out) : out_(out) {}

  bool ok() const { return ok_; }
  std::size_t size() const { return pos_; }  // bytes written so far

  void u8(std::uint8_t v) { put<1>(v, store_u8); }
  void u16(std::uint16_t v) { put<2>(v, store_u16); }
  void u32(std::uint32_t v) { put<4>(v, store_u32); }
  void u64(std::uint64_t v) { put<8>(v, store_u64); }
  void f32(float v) { put<4>(v, store_f32); }
  void f64(double v) { put<8>(v, store_f64); }
  void zeros(std::size_t n) {
    if (std::byte* p = take(n)) std::memset(p, 0, n);
  }
  void bytes(std::span<const std::byte> b) {
    if (std::byte* p = take(b.size()); p != nullptr && !b.empty()) {
      std::memcpy(p, b.data(), b.size());
    }
  }
  // Reserves n bytes for the caller to fill (nullptr when they do not fit).
  std::byte* take(std::size_t n) {
    if (!ok_ || out_.size() - pos_ < n) {
      ok_ = false;
      return nullptr;
    }
    std::byte* p = out_.data() + pos_;
    pos_ += n;
    return p;
  }

 private:
  template <std::size_t N, typename T, typename F>
  void put(T v, F store) {
    if (std::byte* p = take(N)) store(p, v);
  }
  std::span<std::byte> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> in) : in_(in) {}

  bool ok() const { return ok_; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }

  std::uint8_t u8() { return get<1>(load_u8); }
  std::uint16_t u16() { return get<2>(load_u16); }
  std::uint32_t u32() { return get<4>(load_u32); }
  std::uint64_t u64() { return get<8>(load_u64); }
  float f32() { return get<4>(load_f32); }
  double f64() { return get<8>(load_f64); }
  // The next n bytes (empty span, and !ok(), when fewer remain).
  std::span<const std::byte> bytes(std::size_t n) {
    if (!ok_ || remaining() < n) {
      ok_ = false;
      return {};
    }
    std::span<const std::byte> s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  template <std::size_t N, typename F>
  auto get(F load) -> decltype(load(nullptr)) {
    std::span<const std::byte> s = bytes(N);
    return s.empty() ? decltype(load(nullptr)){} : load(s.data());
  }
  std::span<const std::byte> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace vigil::wire
