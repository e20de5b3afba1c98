#include "hal/sim/recorder.hpp"

#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <limits>
#include <system_error>

namespace vigil::sim {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path, int err) {
  throw RecordError(what + " '" + path.string() + "': " + std::strerror(err));
}

File open_for_write(const std::filesystem::path& path) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) fail("cannot create file", path, errno);
  return f;
}

void write_bytes(std::FILE* f, const void* data, std::size_t n, const std::filesystem::path& path) {
  if (n > 0 && std::fwrite(data, 1, n, f) != n) fail("cannot write", path, errno);
}

// Closing flushes: a full disk often shows only here.
void close_checked(File f, const std::filesystem::path& path) {
  std::FILE* raw = f.release();
  if (std::fclose(raw) != 0) fail("cannot write", path, errno);
}

void write_file(const std::filesystem::path& path, const std::string& header, const void* data,
                std::size_t n) {
  File f = open_for_write(path);
  write_bytes(f.get(), header.data(), header.size(), path);
  write_bytes(f.get(), data, n, path);
  close_checked(std::move(f), path);
}

void check_size(int width, int height, std::size_t n, const std::filesystem::path& path) {
  if (width <= 0 || height <= 0 ||
      n != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw std::invalid_argument("image for '" + path.string() + "': " + std::to_string(n) +
                                " pixels do not match " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
}

std::string pgm_header(int width, int height, int maxval) {
  return "P5\n" + std::to_string(width) + " " + std::to_string(height) + "\n" +
         std::to_string(maxval) + "\n";
}

std::string frame_name(const char* stem, std::uint64_t index, const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06llu.%s", stem, static_cast<unsigned long long>(index), ext);
  return buf;
}

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Shortest decimal that reads back to the same double (bit-exact calibration in the sidecar).
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool safe_folder_name(const std::string& id) {
  if (id.empty() || id[0] == '-') return false;
  for (const char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  }
  return true;
}

void create_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw RecordError("cannot create directory '" + dir.string() + "': " + ec.message());
  if (!std::filesystem::is_directory(dir, ec)) {
    throw RecordError("cannot create directory '" + dir.string() + "': not a directory");
  }
}

}  // namespace

// --- file formats ----------------------------------------------------------------------------

void write_pgm(const std::filesystem::path& path, int width, int height,
               std::span<const std::uint8_t> pixels) {
  check_size(width, height, pixels.size(), path);
  write_file(path, pgm_header(width, height, 255), pixels.data(), pixels.size());
}

void write_pgm(const std::filesystem::path& path, int width, int height,
               std::span<const std::uint16_t> pixels) {
  check_size(width, height, pixels.size(), path);
  std::vector<std::uint8_t> bytes(2 * pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {  // Netpbm: most significant byte first
    bytes[2 * i] = static_cast<std::uint8_t>(pixels[i] >> 8);
    bytes[2 * i + 1] = static_cast<std::uint8_t>(pixels[i] & 0xFF);
  }
  write_file(path, pgm_header(width, height, 65535), bytes.data(), bytes.size());
}

std::string npy_header_f32(int rows, int cols) {
  // Format spec v1.0: magic "\x93NUMPY", version 1.0, uint16 little-endian header length, then an
  // ASCII dict padded with spaces and ended by '\n' so that the data starts at a multiple of 64.
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) +
                     ", " + std::to_string(cols) + "), }";
  constexpr std::size_t kPreamble = 10;  // magic (6) + version (2) + header length (2)
  const std::size_t unpadded = kPreamble + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  h += static_cast<char>(dict.size() & 0xFF);
  h += static_cast<char>((dict.size() >> 8) & 0xFF);
  return h + dict;
}

void write_npy(const std::filesystem::path& path, int rows, int cols, std::span<const float> data) {
  check_size(cols, rows, data.size(), path);
  std::vector<std::uint8_t> bytes(4 * data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {  // explicit little-endian, whatever the host
    const std::uint32_t u = std::bit_cast<std::uint32_t>(data[i]);
    for (int b = 0; b < 4; ++b)
      bytes[4 * i + b] = static_cast<std::uint8_t>(u >> (8 * b));
  }
  write_file(path, npy_header_f32(rows, cols), bytes.data(), bytes.size());
}

std::uint16_t range_to_mm(float range_m, bool valid) {
  if (!valid || !std::isfinite(range_m)) return 0;
  const double mm = std::round(static_cast<double>(range_m) * 1000.0);
  if (mm < 1.0) return 1;  // 0 means invalid: a valid reading must stay distinguishable
  if (mm > 65535.0) return 65535;
  return static_cast<std::uint16_t>(mm);
}

// --- recorder --------------------------------------------------------------------------------

struct Recorder::CameraState {
  RecordedCamera info;
  std::filesystem::path dir;
  std::filesystem::path sidecar_path;
  File sidecar;
  std::uint64_t frames = 0;
  // Conversion scratch, sized once.
  std::vector<std::uint16_t> mm;
  std::vector<std::uint8_t> mask;
  std::vector<float> range;
};

namespace {

void print(std::FILE* f, const std::filesystem::path& path, const char* format, ...)
    __attribute__((format(printf, 3, 4)));

void print(std::FILE* f, const std::filesystem::path& path, const char* format, ...) {
  va_list args;
  va_start(args, format);
  const int r = std::vfprintf(f, format, args);
  va_end(args);
  if (r < 0) fail("cannot write", path, errno);
}

void write_sidecar_header(std::FILE* f, const std::filesystem::path& p, const RecordedCamera& c,
                          const RecorderOptions& o) {
  const cam::Intrinsics& k = c.model.intrinsics;
  const bool pmd = c.model.type == cam::SensorType::kPmd;
  print(f, p, "# Vigil simulated camera recording; layout and formats: hal/sim/RECORDING.md\n");
  print(f, p, "format_version: 1\nid: %s\n", c.id.c_str());
  if (c.node_id != 0) print(f, p, "node_id: %u\n", static_cast<unsigned>(c.node_id));
  print(f, p, "type: %s\nlevel: %d\n", pmd ? "pmd" : "colour", c.level);
  print(f, p, "width: %d\nheight: %d\nfps: %s\n", k.width, k.height, num(c.model.fps).c_str());
  print(f, p, "intrinsics: {fx: %s, fy: %s, cx: %s, cy: %s}\n", num(k.fx).c_str(),
        num(k.fy).c_str(), num(k.cx).c_str(), num(k.cy).c_str());
  print(f, p, "camera_matrix: [[%s, 0, %s], [0, %s, %s], [0, 0, 1]]\n", num(k.fx).c_str(),
        num(k.cx).c_str(), num(k.fy).c_str(), num(k.cy).c_str());
  print(f, p, "distortion: [%s, %s, %s, %s, %s]  # OpenCV order k1 k2 p1 p2 k3\n",
        num(k.k1).c_str(), num(k.k2).c_str(), num(k.p1).c_str(), num(k.p2).c_str(),
        num(k.k3).c_str());
  print(f, p,
        "# world = camera_to_world * camera; camera axes as OpenCV (x right, y down, z forward),\n"
        "# world z up; row-major 4x4\ncamera_to_world:\n");
  const Eigen::Matrix4d m = c.model.camera_to_world.matrix();
  for (int r = 0; r < 4; ++r) {
    print(f, p, "  - [%s, %s, %s, %s]\n", num(m(r, 0)).c_str(), num(m(r, 1)).c_str(),
          num(m(r, 2)).c_str(), num(m(r, 3)).c_str());
  }
  print(f, p, "near_m: %s\nfar_m: %s\n", num(c.model.near_m).c_str(), num(c.model.far_m).c_str());
  print(f, p, "units: {length: m, time: s, angle: rad}\n");
  if (!pmd) print(f, p, "bayer_pattern: RGGB\n");
  if (o.workcell) {
    const geo::Aabb& v = o.workcell->monitored_volume;
    print(f, p, "workcell:  # what the camera's pipeline needs of the cell\n");
    print(f, p, "  monitored_volume: {min: [%s, %s, %s], max: [%s, %s, %s]}\n",
          num(v.min.x()).c_str(), num(v.min.y()).c_str(), num(v.min.z()).c_str(),
          num(v.max.x()).c_str(), num(v.max.y()).c_str(), num(v.max.z()).c_str());
    print(f, p, "  robot_urdf: %s\n", yaml_quote(o.workcell->robot_urdf.string()).c_str());
    print(f, p, "  robot_base:  # URDF root link -> world, row-major 4x4\n");
    const Eigen::Matrix4d b = o.workcell->robot_base.matrix();
    for (int r = 0; r < 4; ++r) {
      print(f, p, "    - [%s, %s, %s, %s]\n", num(b(r, 0)).c_str(), num(b(r, 1)).c_str(),
            num(b(r, 2)).c_str(), num(b(r, 3)).c_str());
    }
    if (!o.workcell->guarded_volumes.empty()) print(f, p, "  guarded_volumes:\n");
    for (const geo::Aabb& g : o.workcell->guarded_volumes) {
      print(f, p, "    - {min: [%s, %s, %s], max: [%s, %s, %s]}\n", num(g.min.x()).c_str(),
            num(g.min.y()).c_str(), num(g.min.z()).c_str(), num(g.max.x()).c_str(),
            num(g.max.y()).c_str(), num(g.max.z()).c_str());
    }
  }
  print(f, p, "files:  # per-frame file kinds; names in frames[].files\n");
  if (pmd) {
    print(f, p,
          "  range_mm: {format: pgm, dtype: uint16, unit: mm, invalid: 0, quantity: "
          "\"radial range, focal point to surface along the pixel ray\"}\n"
          "  valid: {format: pgm, dtype: uint8, valid: 255, invalid: 0}\n"
          "  range_m: {format: npy, dtype: float32, unit: m, invalid: \"NaN\", quantity: "
          "\"radial range\"}\n"
          "  amplitude: {format: npy, dtype: float32, unit: \"1 (normalised 0..1)\"}\n");
  } else {
    print(f, p,
          "  bayer: {format: pgm, dtype: uint8, pattern: RGGB, quantity: "
          "\"raw mosaic, row 0 R G R G ..., row 1 G B G B ...\"}\n");
  }
  if (o.truth) {
    print(f, p, "  truth: {format: pgm, dtype: uint16, quantity: \"ground-truth id per pixel\"}\n");
    print(f, p, "truth_ids: {0: none, 1: background, 2: robot");
    for (std::size_t i = 0; i < o.object_ids.size(); ++i) {
      print(f, p, ", %zu: %s", i + 3, yaml_quote(o.object_ids[i]).c_str());
    }
    print(f, p, "}\n");
  }
  if (c.background_frames != 0) {
    print(f, p, "background_frames: %llu  # frames 0..%llu show the empty cell\n",
          static_cast<unsigned long long>(c.background_frames),
          static_cast<unsigned long long>(c.background_frames - 1));
  }
  print(f, p, "frames:  # t = index / fps\n");
  if (std::fflush(f) != 0) fail("cannot write", p, errno);
}

}  // namespace

Recorder::Recorder(const std::filesystem::path& dir, std::vector<RecordedCamera> cameras,
                   RecorderOptions options)
    : dir_(dir), options_(std::move(options)) {
  for (const RecordedCamera& c : cameras) {
    if (!safe_folder_name(c.id)) {
      throw std::invalid_argument("camera id '" + c.id + "' is not a safe folder name");
    }
  }
  create_dir(dir_);
  {
    const std::filesystem::path p = dir_ / "recording.yaml";
    File f = open_for_write(p);
    print(f.get(), p, "# Vigil simulator recording; layout: hal/sim/RECORDING.md\n");
    print(f.get(), p, "format_version: 1\nscenario: %s\nseed: %llu\ncameras: [",
          yaml_quote(options_.scenario).c_str(), static_cast<unsigned long long>(options_.seed));
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      print(f.get(), p, "%s%s", i > 0 ? ", " : "", cameras[i].id.c_str());
    }
    print(f.get(), p, "]\n");
    close_checked(std::move(f), p);
  }
  for (RecordedCamera& c : cameras) {
    auto s = std::make_unique<CameraState>();
    s->dir = dir_ / c.id;
    create_dir(s->dir);
    s->sidecar_path = s->dir / "camera.yaml";
    s->sidecar = open_for_write(s->sidecar_path);
    write_sidecar_header(s->sidecar.get(), s->sidecar_path, c, options_);
    const std::size_t n = static_cast<std::size_t>(c.model.intrinsics.width) *
                          static_cast<std::size_t>(c.model.intrinsics.height);
    if (c.model.type == cam::SensorType::kPmd) {
      s->mm.resize(n);
      s->mask.resize(n);
      s->range.resize(n);
    }
    s->info = std::move(c);
    cameras_.push_back(std::move(s));
  }
}

Recorder::~Recorder() = default;  // File closes each sidecar; errors there are not reported

std::filesystem::path Recorder::camera_dir(std::size_t camera) const {
  return cameras_.at(camera)->dir;
}

void Recorder::append_frame(CameraState& c, std::uint64_t index, double t_s,
                            const std::string& files) {
  if (!c.sidecar) throw std::logic_error("Recorder: frame written after finish()");
  // One line per frame, flushed: the sidecar stays valid YAML if the run is cut short.
  print(c.sidecar.get(), c.sidecar_path, "  - {index: %llu, t: %.9f, files: {%s}}\n",
        static_cast<unsigned long long>(index), t_s, files.c_str());
  if (std::fflush(c.sidecar.get()) != 0) fail("cannot write", c.sidecar_path, errno);
  ++c.frames;
}

void Recorder::write_depth(std::size_t camera, std::uint64_t index, double t_s,
                           const DepthFrameView& f) {
  CameraState& c = *cameras_.at(camera);
  const cam::Intrinsics& k = c.info.model.intrinsics;
  const std::size_t n = c.mm.size();
  if (c.info.model.type != cam::SensorType::kPmd || f.width != k.width || f.height != k.height ||
      f.range_m.size() != n || f.valid.size() != n || f.amplitude.size() != n ||
      (options_.truth && f.truth.size() != n)) {
    throw std::invalid_argument("Recorder::write_depth: frame does not match PMD camera '" +
                                c.info.id + "'");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const bool valid = f.valid[i] != 0;
    c.mm[i] = range_to_mm(f.range_m[i], valid);
    c.mask[i] = valid ? 255 : 0;
    c.range[i] = valid ? f.range_m[i] : std::numeric_limits<float>::quiet_NaN();
  }
  const std::string mm = frame_name("range_mm", index, "pgm");
  const std::string mask = frame_name("valid", index, "pgm");
  const std::string range = frame_name("range_m", index, "npy");
  const std::string amp = frame_name("amplitude", index, "npy");
  write_pgm(c.dir / mm, f.width, f.height, std::span<const std::uint16_t>(c.mm));
  write_pgm(c.dir / mask, f.width, f.height, std::span<const std::uint8_t>(c.mask));
  write_npy(c.dir / range, f.height, f.width, c.range);
  write_npy(c.dir / amp, f.height, f.width, f.amplitude);
  std::string files =
      "range_mm: " + mm + ", valid: " + mask + ", range_m: " + range + ", amplitude: " + amp;
  if (options_.truth) {
    const std::string truth = frame_name("truth", index, "pgm");
    write_pgm(c.dir / truth, f.width, f.height, std::span<const std::uint16_t>(f.truth));
    files += ", truth: " + truth;
  }
  append_frame(c, index, t_s, files);
}

void Recorder::write_colour(std::size_t camera, std::uint64_t index, double t_s,
                            const BayerFrameView& f) {
  CameraState& c = *cameras_.at(camera);
  const cam::Intrinsics& k = c.info.model.intrinsics;
  const std::size_t n = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  if (c.info.model.type != cam::SensorType::kColour || f.width != k.width || f.height != k.height ||
      f.raw.size() != n || (options_.truth && f.truth.size() != n)) {
    throw std::invalid_argument("Recorder::write_colour: frame does not match colour camera '" +
                                c.info.id + "'");
  }
  const std::string bayer = frame_name("bayer", index, "pgm");
  write_pgm(c.dir / bayer, f.width, f.height, std::span<const std::uint8_t>(f.raw));
  std::string files = "bayer: " + bayer;
  if (options_.truth) {
    const std::string truth = frame_name("truth", index, "pgm");
    write_pgm(c.dir / truth, f.width, f.height, std::span<const std::uint16_t>(f.truth));
    files += ", truth: " + truth;
  }
  append_frame(c, index, t_s, files);
}

void Recorder::finish() {
  for (auto& c : cameras_) {
    if (!c->sidecar) continue;
    print(c->sidecar.get(), c->sidecar_path, "frame_count: %llu  # written last: complete\n",
          static_cast<unsigned long long>(c->frames));
    close_checked(std::move(c->sidecar), c->sidecar_path);
  }
}

}  // namespace vigil::sim
