#pragma once
// Reading the frame files of a recording (hal/sim/RECORDING.md) without heap allocation: a
// whole file into a buffer allocated at open (POSIX open/read/close), then in-place parsing of
// binary PGM (Netpbm P5: 8-bit maxval 255, 16-bit maxval 65535 with big-endian samples) and
// numpy .npy version 1.0 little-endian float32 ('<f4', C order). Every check names what is
// wrong in a fixed-size message ("shape (120, 150) != (120, 160)", "maxval 1000 != 255"), so
// a corrupt recording is reported, never crashed on.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace vigil::replay {

// A fixed-capacity message (longer text is cut): formatting it never allocates.
class Message {
 public:
  void set(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void clear() { length_ = 0; }
  std::string_view view() const { return {text_.data(), length_}; }
  const char* c_str() const { return text_.data(); }

 private:
  std::array<char, 768> text_{};
  std::size_t length_ = 0;
};

// Reads the file at `path` into `buffer`; `size` receives the byte count. False with `error`
// set when it cannot be opened or read, or does not fit the buffer ("larger than N bytes": the
// buffer is sized for the largest valid file plus one byte). Retries on EINTR. No heap.
bool read_file(const char* path, std::span<std::uint8_t> buffer, std::size_t& size, Message& error);

// Checks that `file` is a binary PGM of exactly width x height with the given maxval (255 or
// 65535) and nothing after the samples; `samples` receives the sample bytes (1 or 2 per pixel,
// big-endian). Comments in the header are allowed, as Netpbm allows them. O(header). No heap.
bool parse_pgm(std::span<const std::uint8_t> file, int width, int height, int maxval,
               std::span<const std::uint8_t>& samples, Message& error);

// Checks that `file` is a .npy version 1.0 of '<f4' values, C order, shape (rows, cols), and
// nothing after the data; `data` receives the little-endian float32 bytes. O(header). No heap.
bool parse_npy_f32(std::span<const std::uint8_t> file, int rows, int cols,
                   std::span<const std::uint8_t>& data, Message& error);

// The largest header parse_pgm and parse_npy_f32 accept (a file needs header + samples bytes).
inline constexpr std::size_t kMaxHeaderBytes = 4096;

// Little-endian float32 / big-endian uint16 sample i of a data span (byte order as the files
// define it, whatever the host's).
float load_f32_le(std::span<const std::uint8_t> data, std::size_t i);
std::uint16_t load_u16_be(std::span<const std::uint8_t> data, std::size_t i);

}  // namespace vigil::replay
