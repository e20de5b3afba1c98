#include "hal/replay/frame_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace vigil::replay {
namespace {

bool is_space(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Netpbm header fields: whitespace and '#' comments (to the end of the line) between them.
class PgmHeader {
 public:
  explicit PgmHeader(std::span<const std::uint8_t> f) : f_(f) {}
  std::size_t pos() const { return pos_; }

  // A decimal field; false when there is none (or beyond 10^9: not a plausible size).
  bool number(long& out) {
    while (pos_ < f_.size() && (is_space(f_[pos_]) || f_[pos_] == '#')) {
      if (f_[pos_] == '#') {
        while (pos_ < f_.size() && f_[pos_] != '\n')
          ++pos_;
      } else {
        ++pos_;
      }
    }
    long v = 0;
    std::size_t digits = 0;
    while (pos_ < f_.size() && f_[pos_] >= '0' && f_[pos_] <= '9' && digits < 10) {
      v = 10 * v + (f_[pos_] - '0');
      ++pos_;
      ++digits;
    }
    out = v;
    return digits > 0 && digits < 10 &&
           (pos_ >= f_.size() || !(f_[pos_] >= '0' && f_[pos_] <= '9'));
  }
  bool end() const { return pos_ >= f_.size(); }
  std::uint8_t peek() const { return f_[pos_]; }
  void skip() { ++pos_; }

 private:
  std::span<const std::uint8_t> f_;
  std::size_t pos_ = 2;  // after the magic
};

// The Python-literal dict of a .npy header: {'descr': '<f4', 'fortran_order': False,
// 'shape': (120, 160), } with any spacing, keys in any order, quotes ' or ".
class NpyDict {
 public:
  explicit NpyDict(std::string_view s) : s_(s) {}

  void ws() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
      ++pos_;
  }
  bool eat(char c) {
    ws();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool string(std::string_view& out) {
    ws();
    if (pos_ >= s_.size() || (s_[pos_] != '\'' && s_[pos_] != '"')) return false;
    const char q = s_[pos_++];
    const std::size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != q)
      ++pos_;
    if (pos_ >= s_.size()) return false;
    out = s_.substr(start, pos_ - start);
    ++pos_;
    return true;
  }
  bool word(std::string_view w) {
    ws();
    if (s_.substr(pos_, w.size()) != w) return false;
    pos_ += w.size();
    return true;
  }
  bool integer(long& out) {
    ws();
    long v = 0;
    std::size_t digits = 0;
    while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9' && digits < 10) {
      v = 10 * v + (s_[pos_] - '0');
      ++pos_;
      ++digits;
    }
    out = v;
    return digits > 0 && digits < 10;
  }
  std::size_t pos() const { return pos_; }
  bool done() {
    ws();
    return pos_ == s_.size();
  }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
};

}  // namespace

void Message::set(const char* format, ...) {
  va_list args;
  va_start(args, format);
  const int r = std::vsnprintf(text_.data(), text_.size(), format, args);
  va_end(args);
  length_ = r < 0 ? 0
                  : (static_cast<std::size_t>(r) < text_.size() ? static_cast<std::size_t>(r)
                                                                : text_.size() - 1);
}

bool read_file(const char* path, std::span<std::uint8_t> buffer, std::size_t& size,
               Message& error) {
  size = 0;
  int fd = -1;
  do {
    fd = ::open(path, O_RDONLY | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    error.set("cannot open: %s", std::strerror(errno));
    return false;
  }
  bool ok = true;
  while (size < buffer.size()) {
    const ssize_t r = ::read(fd, buffer.data() + size, buffer.size() - size);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      error.set("cannot read: %s", std::strerror(errno));
      ok = false;
      break;
    }
    if (r == 0) break;
    size += static_cast<std::size_t>(r);
  }
  ::close(fd);  // read-only: nothing is lost if close reports an error
  if (ok && size == buffer.size()) {
    error.set("larger than %zu bytes: not a frame of this camera", buffer.size() - 1);
    ok = false;
  }
  return ok;
}

bool parse_pgm(std::span<const std::uint8_t> file, int width, int height, int maxval,
               std::span<const std::uint8_t>& samples, Message& error) {
  if (file.size() < 2) {
    error.set("truncated: %zu bytes, no PGM header", file.size());
    return false;
  }
  if (file[0] != 'P' || file[1] != '5') {
    const bool printable = file[0] >= 0x20 && file[0] < 0x7F && file[1] >= 0x20 && file[1] < 0x7F;
    if (printable) {
      error.set("not a binary PGM: magic '%c%c', expected 'P5'", file[0], file[1]);
    } else {
      error.set("not a binary PGM: magic 0x%02x 0x%02x, expected 'P5'", file[0], file[1]);
    }
    return false;
  }
  PgmHeader h(file.first(std::min(file.size(), kMaxHeaderBytes)));
  long w = 0, hh = 0, m = 0;
  if (!h.number(w) || !h.number(hh) || !h.number(m)) {
    error.set("bad PGM header: expected width, height and maxval");
    return false;
  }
  if (h.end() || !is_space(h.peek())) {
    error.set("bad PGM header: no whitespace after maxval");
    return false;
  }
  h.skip();  // exactly one whitespace character before the samples
  if (w != width || hh != height) {
    error.set("size %ldx%ld != %dx%d", w, hh, width, height);
    return false;
  }
  if (m != maxval) {
    error.set("maxval %ld != %d (%s image expected)", m, maxval, maxval > 255 ? "16-bit" : "8-bit");
    return false;
  }
  const std::size_t bytes =
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * (maxval > 255 ? 2u : 1u);
  const std::size_t available = file.size() - h.pos();
  if (available < bytes) {
    error.set("truncated: %zu of %zu sample bytes", available, bytes);
    return false;
  }
  if (available > bytes) {
    error.set("%zu bytes after the %zu sample bytes", available - bytes, bytes);
    return false;
  }
  samples = file.subspan(h.pos(), bytes);
  return true;
}

bool parse_npy_f32(std::span<const std::uint8_t> file, int rows, int cols,
                   std::span<const std::uint8_t>& data, Message& error) {
  constexpr std::size_t kPreamble = 10;  // magic (6), version (2), header length (2)
  static constexpr std::uint8_t kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (file.size() < kPreamble) {
    error.set("truncated: %zu bytes, no .npy header", file.size());
    return false;
  }
  if (std::memcmp(file.data(), kMagic, sizeof kMagic) != 0) {
    error.set("not a .npy file: bad magic (expected \\x93NUMPY)");
    return false;
  }
  if (file[6] != 1 || file[7] != 0) {
    error.set("unsupported .npy version %u.%u (expected 1.0)", file[6], file[7]);
    return false;
  }
  const std::size_t header_len = file[8] | (std::size_t{file[9]} << 8);
  if (kPreamble + header_len > file.size()) {
    error.set("truncated: header of %zu bytes, file of %zu", header_len, file.size());
    return false;
  }
  if (kPreamble + header_len > kMaxHeaderBytes) {
    error.set("header of %zu bytes is larger than %zu", header_len, kMaxHeaderBytes);
    return false;
  }
  const std::string_view text(reinterpret_cast<const char*>(file.data() + kPreamble), header_len);
  NpyDict d(text);
  bool have_descr = false, have_order = false, have_shape = false;
  long shape[2] = {0, 0};
  int dims = 0;
  auto bad = [&](const char* what) {
    error.set("bad .npy header at byte %zu: %s", kPreamble + d.pos(), what);
    return false;
  };
  if (!d.eat('{')) return bad("expected '{'");
  for (;;) {
    if (d.eat('}')) break;
    std::string_view key;
    if (!d.string(key)) return bad("expected a quoted key");
    if (!d.eat(':')) return bad("expected ':'");
    if (key == "descr") {
      std::string_view descr;
      if (!d.string(descr)) return bad("descr: expected a quoted type");
      if (descr != "<f4") {
        error.set("dtype '%.*s' != '<f4' (little-endian float32)", static_cast<int>(descr.size()),
                  descr.data());
        return false;
      }
      have_descr = true;
    } else if (key == "fortran_order") {
      if (d.word("True")) {
        error.set("fortran_order True: expected C order (False)");
        return false;
      }
      if (!d.word("False")) return bad("fortran_order: expected True or False");
      have_order = true;
    } else if (key == "shape") {
      if (!d.eat('(')) return bad("shape: expected '('");
      while (!d.eat(')')) {  // (rows, cols), also with a trailing comma
        long v = 0;
        if (!d.integer(v)) return bad("shape: expected an integer");
        if (dims < 2) shape[dims] = v;
        ++dims;
        if (d.eat(')')) break;
        if (!d.eat(',')) return bad("shape: expected ',' or ')'");
      }
      have_shape = true;
    } else {
      error.set("bad .npy header: unknown key '%.*s'", static_cast<int>(key.size()), key.data());
      return false;
    }
    if (d.eat(',')) continue;
    if (d.eat('}')) break;
    return bad("expected ',' or '}'");
  }
  if (!d.done()) return bad("text after the closing '}'");
  if (!have_descr || !have_order || !have_shape) {
    error.set("bad .npy header: missing %s", !have_descr   ? "descr"
                                             : !have_order ? "fortran_order"
                                                           : "shape");
    return false;
  }
  if (dims != 2) {
    error.set("%d-dimensional array, expected shape (%d, %d)", dims, rows, cols);
    return false;
  }
  if (shape[0] != rows || shape[1] != cols) {
    error.set("shape (%ld, %ld) != (%d, %d)", shape[0], shape[1], rows, cols);
    return false;
  }
  const std::size_t bytes = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * 4u;
  const std::size_t available = file.size() - kPreamble - header_len;
  if (available < bytes) {
    error.set("truncated: %zu of %zu data bytes", available, bytes);
    return false;
  }
  if (available > bytes) {
    error.set("%zu bytes after the %zu data bytes", available - bytes, bytes);
    return false;
  }
  data = file.subspan(kPreamble + header_len, bytes);
  return true;
}

float load_f32_le(std::span<const std::uint8_t> data, std::size_t i) {
  const std::uint8_t* p = data.data() + 4 * i;
  const std::uint32_t u = std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) |
                          (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
  return std::bit_cast<float>(u);
}

std::uint16_t load_u16_be(std::span<const std::uint8_t> data, std::size_t i) {
  return static_cast<std::uint16_t>((data[2 * i] << 8) | data[2 * i + 1]);
}

}  // namespace vigil::replay
