#include "shared/camera/camera_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <tuple>

#include "shared/camera/distortion.hpp"

namespace vigil::cam {
namespace {

using config::Range;
using config::YamlNode;

constexpr std::size_t kMaxIdLength = 31;
constexpr std::int64_t kMaxImageSide = 16384;
// Workcell scale (as the scenario reader): a translation beyond 100 m is millimetres typed as
// metres.
const Range kCoordinate = Range::closed(-100.0, 100.0);
// How far a hand-written rotation may be from orthonormal (6 significant digits); the recorder
// writes round-trip digits, orthonormal to ~1e-16.
constexpr double kRigidTolerance = 1e-6;

constexpr std::array<std::string_view, kFrameFileKinds> kKindNames = {
    "range_mm", "valid", "range_m", "amplitude", "bayer", "truth"};
// The format and dtype each kind is written in (RECORDING.md, "File formats").
struct KindFormat {
  std::string_view format, dtype;
};
constexpr std::array<KindFormat, kFrameFileKinds> kKindFormats = {{{"pgm", "uint16"},
                                                                   {"pgm", "uint8"},
                                                                   {"npy", "float32"},
                                                                   {"npy", "float32"},
                                                                   {"pgm", "uint8"},
                                                                   {"pgm", "uint16"}}};

const char* type_name(SensorType type) {
  return type == SensorType::kPmd ? "pmd" : "colour";
}

std::string kinds_of(SensorType type) {
  std::string s;
  for (std::size_t k = 0; k < kFrameFileKinds; ++k) {
    if (!records(type, static_cast<FrameFileKind>(k))) continue;
    if (!s.empty()) s += ", ";
    s += kKindNames[k];
  }
  return s;
}

std::string fmt(double v) {
  return config::format_number(v);
}

// Six significant digits: for derived quantities (a determinant, an error) in messages.
std::string fmt6(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string parse_id(const YamlNode& n) {
  return config::parse_plain_id(n, kMaxIdLength, "camera id");
}

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

// camera_matrix: [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], equal to the intrinsics.
void check_camera_matrix(const YamlNode& n, const Intrinsics& k) {
  const auto rows = n.items(3, 3);
  const double want[3][3] = {{k.fx, 0, k.cx}, {0, k.fy, k.cy}, {0, 0, 1}};
  const char* names[3][3] = {{"intrinsics.fx", "0", "intrinsics.cx"},
                             {"0", "intrinsics.fy", "intrinsics.cy"},
                             {"0", "0", "1"}};
  for (std::size_t r = 0; r < 3; ++r) {
    double got[3];
    rows[r].as_numbers(got);
    for (std::size_t c = 0; c < 3; ++c) {
      if (close(got[c], want[r][c])) continue;
      rows[r][c].fail(fmt(got[c]) + " does not match " + names[r][c] +
                      (names[r][c][0] == 'i' ? " = " + fmt(want[r][c]) : std::string()));
    }
  }
}

// A 4x4 row-major rigid transform: rotation rows orthonormal with det +1, last row 0 0 0 1,
// translation at workcell scale.
geo::Pose parse_pose(const YamlNode& n) {
  const auto rows = n.items(4, 4);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    double v[4];
    rows[static_cast<std::size_t>(r)].as_numbers(v);
    for (int c = 0; c < 4; ++c)
      m(r, c) = v[c];
  }
  if (!(m(3, 0) == 0 && m(3, 1) == 0 && m(3, 2) == 0 && m(3, 3) == 1)) {
    rows[3].fail("the last row of a rigid transform must be [0, 0, 0, 1], got [" + fmt(m(3, 0)) +
                 ", " + fmt(m(3, 1)) + ", " + fmt(m(3, 2)) + ", " + fmt(m(3, 3)) + "]");
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  const double err = (rot * rot.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= kRigidTolerance)) {
    n.fail("rows 0..2 are not a rotation: |R R^T - I| = " + fmt6(err) + " > " +
           fmt(kRigidTolerance) + " (not a rigid transform; give the rotation to 7 digits)");
  }
  if (!(rot.determinant() > 0)) {
    n.fail("the rotation is a reflection (det R = " + fmt6(rot.determinant()) +
           "), not a rigid transform");
  }
  for (int r = 0; r < 3; ++r) {
    if (!kCoordinate.contains(m(r, 3))) {
      rows[static_cast<std::size_t>(r)][3].fail("translation must be " + kCoordinate.describe() +
                                                " m, got " + fmt(m(r, 3)));
    }
  }
  geo::Pose p = geo::Pose::Identity();
  p.linear() = rot;
  p.translation() = m.topRightCorner<3, 1>();
  return p;
}

void check_units(const YamlNode& n) {
  n.expect_keys({"length", "time", "angle"});
  const std::pair<std::string_view, std::string_view> want[] = {
      {"length", "m"}, {"time", "s"}, {"angle", "rad"}};
  for (const auto& [key, unit] : want) {
    const auto u = n.find(key);
    if (u && u->as_string() != unit) {
      u->fail("must be '" + std::string(unit) + "' (Vigil files use SI units only), got '" +
              u->as_string() + "'");
    }
  }
}

wire::BayerPattern parse_pattern(const YamlNode& n) {
  return n.as_enum<wire::BayerPattern>({{"RGGB", wire::BayerPattern::kRggb},
                                        {"GRBG", wire::BayerPattern::kGrbg},
                                        {"GBRG", wire::BayerPattern::kGbrg},
                                        {"BGGR", wire::BayerPattern::kBggr}});
}

// files: {kind: {format, dtype, unit, ...}}: the kinds this recording has, each checked against
// the camera type and against the format the kind is written in.
void parse_kinds(const YamlNode& n, SensorType type, const std::optional<YamlNode>& pattern,
                 CameraFile& out) {
  n.expect_keys(std::span<const std::string_view>(kKindNames));
  for (std::size_t k = 0; k < kFrameFileKinds; ++k) {
    const auto d = n.find(kKindNames[k]);
    if (!d) continue;
    if (!records(type, static_cast<FrameFileKind>(k))) {
      d->fail(std::string("a ") + type_name(type) + " camera records no " +
              std::string(kKindNames[k]) + " files (its kinds: " + kinds_of(type) + ")");
    }
    d->expect_keys({"format", "dtype", "unit", "invalid", "valid", "quantity", "pattern"});
    const KindFormat want = kKindFormats[k];
    const std::string format = d->get("format").as_string();
    if (format != want.format) {
      d->fail_member("format", "must be " + std::string(want.format) + " for " +
                                   std::string(kKindNames[k]) + " files, got '" + format + "'");
    }
    const std::string dtype = d->get("dtype").as_string();
    if (dtype != want.dtype) {
      d->fail_member("dtype", "must be " + std::string(want.dtype) + " for " +
                                  std::string(kKindNames[k]) + " files, got '" + dtype + "'");
    }
    for (const char* key : {"unit", "invalid", "valid", "quantity"}) {
      if (const auto v = d->find(key)) v->as_string();  // documentation: any scalar
    }
    if (const auto p = d->find("pattern")) {
      if (static_cast<FrameFileKind>(k) != FrameFileKind::kBayer) {
        p->fail("only bayer files have a pattern");
      }
      if (parse_pattern(*p) != out.bayer_pattern) {
        p->fail("'" + p->as_string() + "' differs from bayer_pattern" +
                (pattern ? " '" + pattern->as_string() + "'" : std::string(" (default RGGB)")));
      }
    }
    out.kinds[k] = true;
  }
}

bool plain_file_name(const std::string& s) {
  return !s.empty() && s != "." && s != ".." && s.find('/') == std::string::npos &&
         s.find('\\') == std::string::npos && s.find('\0') == std::string::npos;
}

ReplayFrame parse_frame(const YamlNode& n, SensorType type, const CameraFile& cam,
                        const ReplayFrame* previous) {
  n.expect_keys({"index", "t", "files"});
  ReplayFrame f;
  const YamlNode index = n.get("index");
  f.index = index.as_unsigned();
  if (previous != nullptr && !(f.index > previous->index)) {
    index.fail("frame indices must increase: " + std::to_string(f.index) + " does not follow " +
               std::to_string(previous->index));
  }
  const YamlNode t = n.get("t");
  f.t_s = t.as_number(Range::non_negative());
  if (previous != nullptr && !(f.t_s > previous->t_s)) {
    t.fail("frame times must increase strictly: " + fmt(f.t_s) + " does not follow " +
           fmt(previous->t_s));
  }
  const YamlNode files = n.get("files");
  files.expect_keys(std::span<const std::string_view>(kKindNames));
  for (std::size_t k = 0; k < kFrameFileKinds; ++k) {
    const auto name = files.find(kKindNames[k]);
    if (!name) {
      if (cam.kinds[k]) {
        files.fail("missing " + std::string(kKindNames[k]) +
                   " (declared in files: every frame has every declared kind)");
      }
      continue;
    }
    if (!records(type, static_cast<FrameFileKind>(k))) {
      name->fail(std::string("a ") + type_name(type) + " camera records no " +
                 std::string(kKindNames[k]) + " files (its kinds: " + kinds_of(type) + ")");
    }
    if (!cam.kinds[k]) {
      name->fail("kind " + std::string(kKindNames[k]) + " is not declared in files");
    }
    f.files[k] = name->as_string();
    if (!plain_file_name(f.files[k])) {
      name->fail("must be a file name in the camera's folder (no '/'), got '" + f.files[k] + "'");
    }
  }
  return f;
}

CameraFile parse_root(const YamlNode& root, const std::string& directory) {
  root.expect_keys({"format_version", "id",         "node_id",
                    "type",           "level",      "width",
                    "height",         "fps",        "intrinsics",
                    "camera_matrix",  "distortion", "camera_to_world",
                    "near_m",         "far_m",      "units",
                    "bayer_pattern",  "workcell",   "background_frames",
                    "files",          "truth_ids",  "frames",
                    "frame_count",    "iidc"});
  CameraFile c;
  c.path = root.source();
  c.directory = directory.empty() ? "." : directory;
  const YamlNode version = root.get("format_version");
  if (version.as_integer() != 1) {
    version.fail("unsupported format version " + std::to_string(version.as_integer()) +
                 " (this build reads version 1)");
  }
  c.id = parse_id(root.get("id"));
  if (const auto node = root.find("node_id")) {
    c.node_id = static_cast<std::uint16_t>(node->as_integer(1, 0xFFFE));
  }
  const SensorType type = root.get("type").as_enum<SensorType>(
      {{"pmd", SensorType::kPmd}, {"colour", SensorType::kColour}});
  c.level = static_cast<int>(root.get("level").as_integer(0, 5));

  const geo::Pose pose = parse_pose(root.get("camera_to_world"));
  c.model = type == SensorType::kPmd ? pmd_vision_19k(pose) : colour_firewire(pose);
  const double max_fps = c.model.fps;  // the preset's rate is the sensor's maximum

  Intrinsics& k = c.model.intrinsics;
  k.width = static_cast<int>(root.get("width").as_integer(1, kMaxImageSide));
  k.height = static_cast<int>(root.get("height").as_integer(1, kMaxImageSide));
  const YamlNode in = root.get("intrinsics");
  in.expect_keys({"fx", "fy", "cx", "cy"});
  k.fx = in.get("fx").as_number(Range::positive());
  k.fy = in.get("fy").as_number(Range::positive());
  k.cx = in.get("cx").as_number();
  k.cy = in.get("cy").as_number();
  // The principal point of a real lens lies on its sensor.
  if (k.cx < -0.5 || k.cx > k.width - 0.5) {
    in.fail_member("cx", "principal point x " + fmt(k.cx) + " lies outside the image width " +
                             std::to_string(k.width));
  }
  if (k.cy < -0.5 || k.cy > k.height - 0.5) {
    in.fail_member("cy", "principal point y " + fmt(k.cy) + " lies outside the image height " +
                             std::to_string(k.height));
  }
  double dist[5];
  root.get("distortion").as_numbers(dist);
  k.k1 = dist[0];
  k.k2 = dist[1];
  k.p1 = dist[2];
  k.p2 = dist[3];
  k.k3 = dist[4];
  if (!valid(k)) root.fail_member("intrinsics", "the intrinsics do not describe a usable camera");
  if (const auto m = root.find("camera_matrix")) check_camera_matrix(*m, k);

  const YamlNode fps = root.get("fps");
  c.model.fps = fps.as_number(Range::positive());
  if (c.model.fps > max_fps) {
    fps.fail("must be <= " + fmt(max_fps) + " (the " + type_name(type) +
             " sensor's maximum), got " + fmt(c.model.fps));
  }
  c.model.near_m = root.get("near_m").as_number(Range::positive());
  const YamlNode far = root.get("far_m");
  c.model.far_m = far.as_number(Range::positive());
  if (!(c.model.far_m > c.model.near_m)) {
    far.fail("must exceed near_m " + fmt(c.model.near_m) + ", got " + fmt(c.model.far_m));
  }
  if (const auto u = root.find("units")) check_units(*u);

  const auto pattern = root.find("bayer_pattern");
  if (pattern) {
    if (type != SensorType::kColour) pattern->fail("a pmd camera has no Bayer pattern");
    c.bayer_pattern = parse_pattern(*pattern);
  }
  if (const auto ids = root.find("truth_ids"); ids && !ids->is_map()) {
    ids->fail("expected a mapping of truth ids to names");
  }

  const auto files = root.find("files");
  if (files) parse_kinds(*files, type, pattern, c);
  if (const auto frames = root.find("frames"); frames && !frames->is_null()) {
    if (!files) {
      root.fail_member("frames", "frames need the files section that declares their file kinds");
    }
    const auto items = frames->items();
    c.frames.reserve(items.size());
    for (const YamlNode& f : items) {
      c.frames.push_back(parse_frame(f, type, c, c.frames.empty() ? nullptr : &c.frames.back()));
    }
  }
  if (const auto bg = root.find("background_frames")) {
    // The first frames show the empty cell (hal/sim/RECORDING.md); they must be listed.
    const std::uint64_t n = bg->as_unsigned();
    if (n > c.frames.size()) {
      bg->fail("says " + std::to_string(n) + " empty-cell frames, the file lists " +
               std::to_string(c.frames.size()) + " frames");
    }
    c.background_frames = n;
  }
  if (const auto count = root.find("frame_count")) {
    const std::uint64_t n = count->as_unsigned();
    if (n != c.frames.size()) {
      count->fail("says " + std::to_string(n) + " frames, the file lists " +
                  std::to_string(c.frames.size()));
    }
    c.complete = true;
  }
  if (const auto w = root.find("workcell")) c.workcell = parse_workcell(*w, directory);
  if (const auto iidc = root.find("iidc")) {
    if (!iidc->is_map()) iidc->fail("expected a mapping (guid, mode, ...)");
    c.iidc = *iidc;
  }
  return c;
}

}  // namespace

namespace {

// {min: [x, y, z], max: [x, y, z]} in metres with max > min on every axis.
geo::Aabb parse_box(const YamlNode& n) {
  n.expect_keys({"min", "max"});
  geo::Aabb b;
  std::tie(b.min, b.max) = n.as_min_max(kCoordinate);
  return b;
}

}  // namespace

std::vector<geo::Aabb> parse_guarded_volumes(const YamlNode& list, const geo::Aabb& monitored) {
  std::vector<geo::Aabb> out;
  for (const YamlNode& item : list.items(0, kMaxGuardedVolumes)) {
    const geo::Aabb g = parse_box(item);
    if (!((g.min.array() >= monitored.min.array()).all() &&
          (g.max.array() <= monitored.max.array()).all()))
      item.fail("must lie inside the monitored volume");
    out.push_back(g);
  }
  return out;
}

Workcell parse_workcell(const YamlNode& n, const std::string& directory) {
  n.expect_keys({"monitored_volume", "robot_urdf", "robot_base", "guarded_volumes"});
  Workcell w;
  w.monitored_volume = parse_box(n.get("monitored_volume"));
  if (const auto list = n.find("guarded_volumes"))
    w.guarded_volumes = parse_guarded_volumes(*list, w.monitored_volume);
  const YamlNode urdf = n.get("robot_urdf");
  std::filesystem::path p(urdf.as_string());
  if (p.empty()) urdf.fail("expected a file path, got an empty string");
  if (p.is_relative()) p = std::filesystem::path(directory.empty() ? "." : directory) / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) urdf.fail("URDF file not found: " + p.string());
  w.robot_urdf = p.string();
  if (const auto base = n.find("robot_base")) w.robot_base = parse_pose(*base);
  return w;
}

const char* to_string(FrameFileKind kind) {
  const auto i = static_cast<std::size_t>(kind);
  return i < kFrameFileKinds ? kKindNames[i].data() : "?";
}

bool records(SensorType type, FrameFileKind kind) {
  switch (kind) {
    case FrameFileKind::kRangeMm:
    case FrameFileKind::kValid:
    case FrameFileKind::kRangeM:
    case FrameFileKind::kAmplitude:
      return type == SensorType::kPmd;
    case FrameFileKind::kBayer:
      return type == SensorType::kColour;
    case FrameFileKind::kTruth:
      return true;
  }
  return false;
}

std::string CameraFile::file_path(const ReplayFrame& frame, FrameFileKind kind) const {
  return directory + "/" + frame.file(kind);
}

CameraFile load_camera_file(const std::string& path) {
  const YamlNode root = YamlNode::load_file(path);
  return parse_root(root, std::filesystem::path(path).parent_path().string());
}

CameraFile parse_camera_file(const std::string& text, const std::string& source_name,
                             const std::string& directory) {
  return parse_root(YamlNode::parse(text, source_name), directory);
}

}  // namespace vigil::cam
