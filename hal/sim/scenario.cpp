#include "hal/sim/scenario.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>
#include <system_error>
#include <tuple>

#include "shared/camera/camera_file.hpp"
#include "shared/camera/distortion.hpp"
#include "shared/config/yaml_reader.hpp"
#include "shared/robot/urdf_loader.hpp"

namespace vigil::sim {
namespace {

using config::Range;
using config::YamlNode;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Angles beyond one turn are almost always degrees typed where radians belong.
const Range kAngle = Range::closed(-kTwoPi, kTwoPi);
const Range kUnit = Range::closed(0.0, 1.0);
// Workcell scale: coordinates and sizes beyond 100 m are almost always millimetres typed as metres.
constexpr double kMaxExtent = 100.0;
const Range kCoordinate = Range::closed(-kMaxExtent, kMaxExtent);
const Range kSize{0.0, kMaxExtent, true, false};
// Longer runs than this are a typo (and would overflow frame counters' practical range).
const Range kDuration{0.0, 1e6, true, false};
constexpr std::size_t kMaxIdLength = robot::kNameLength - 1;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string parse_id(const YamlNode& n) {
  return config::parse_plain_id(n, kMaxIdLength, "id");
}

Material parse_material(const YamlNode& n, Material m) {
  if (const auto a = n.find("albedo")) {
    const geo::Vec3 rgb = a->as_vec3(kUnit);
    for (int i = 0; i < 3; ++i)
      m.albedo[i] = static_cast<std::uint8_t>(std::lround(rgb[i] * 255.0));
  }
  m.reflectivity = static_cast<float>(n.number_or("reflectivity", m.reflectivity, kUnit));
  if (const auto t = n.find("textured")) m.textured = t->as_bool();
  return m;
}

Material rgb(double r, double g, double b, float reflectivity, bool textured = false) {
  Material m;
  m.albedo = {static_cast<std::uint8_t>(std::lround(r * 255.0)),
              static_cast<std::uint8_t>(std::lround(g * 255.0)),
              static_cast<std::uint8_t>(std::lround(b * 255.0))};
  m.reflectivity = reflectivity;
  m.textured = textured;
  return m;
}

geo::Aabb parse_min_max(const YamlNode& n) {
  geo::Aabb box;
  std::tie(box.min, box.max) = n.as_min_max(kCoordinate);
  return box;
}

// A box given by min/max or by center/size (exactly one of the two forms).
geo::Aabb parse_box_extent(const YamlNode& n) {
  const bool corners = n.has("min") || n.has("max");
  const bool centred = n.has("center") || n.has("size");
  if (corners && centred) n.fail("give either min and max, or center and size, not both");
  if (!corners && !centred) n.fail("missing the box extent: give min and max, or center and size");
  if (corners) return parse_min_max(n);
  const geo::Vec3 c = n.get("center").as_vec3(kCoordinate);
  const geo::Vec3 s = n.get("size").as_vec3(kSize);
  geo::Aabb box;
  box.min = c - 0.5 * s;
  box.max = c + 0.5 * s;
  return box;
}

void check_increasing(const YamlNode& item, double t, const double* previous) {
  if (previous != nullptr && !(t > *previous)) {
    item.fail_member("t", "times must increase strictly: " + config::format_number(t) +
                              " does not follow " + config::format_number(*previous));
  }
}

geo::Pose parse_base(const YamlNode& robot) {
  const auto base = robot.find("base");
  if (!base) return geo::Pose::Identity();
  base->expect_keys({"position", "rpy"});
  const auto p = base->find("position");
  const auto r = base->find("rpy");
  return pose_from_xyz_rpy(p ? p->as_vec3(kCoordinate) : geo::Vec3::Zero(),
                           r ? r->as_vec3(kAngle) : geo::Vec3::Zero());
}

robot::KinematicModel load_robot_model(const YamlNode& urdf_node,
                                       const std::filesystem::path& resolved) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(resolved, ec)) {
    urdf_node.fail("URDF file not found: " + resolved.string());
  }
  try {
    return robot::load_urdf(resolved.string());
  } catch (const config::Error& e) {
    // Keep the URDF's own location (file, element) and add where the scenario refers to it.
    urdf_node.fail(std::string("cannot load URDF: ") + e.what());
  }
}

// Movable joint of each joint-vector index.
std::array<const robot::Joint*, robot::kMaxJoints> joints_by_q_index(
    const robot::KinematicModel& m) {
  std::array<const robot::Joint*, robot::kMaxJoints> out{};
  for (int j = 0; j < m.joint_count; ++j) {
    const robot::Joint& joint = m.joints[j];
    if (joint.type != robot::JointType::kFixed && joint.q_index >= 0 &&
        joint.q_index < robot::kMaxJoints) {
      out[joint.q_index] = &joint;
    }
  }
  return out;
}

RobotSpec parse_robot(const YamlNode& n, const std::filesystem::path& base_dir) {
  n.expect_keys({"urdf", "base", "trajectory", "albedo", "reflectivity"});
  RobotSpec r;
  const YamlNode urdf_node = n.get("urdf");
  const std::string urdf = urdf_node.as_string();
  if (urdf.empty()) urdf_node.fail("expected a file path, got an empty string");
  r.urdf = std::filesystem::path(urdf);
  if (r.urdf.is_relative()) r.urdf = base_dir / r.urdf;
  r.urdf = r.urdf.lexically_normal();
  r.base_to_world = parse_base(n);
  r.material = parse_material(n, rgb(0.90, 0.62, 0.12, 0.6f));
  r.model = load_robot_model(urdf_node, r.urdf);
  r.model.base_to_world = r.base_to_world;

  const int dof = r.model.dof;
  const auto joint_of = joints_by_q_index(r.model);
  const JointWaypoint* previous = nullptr;
  for (const YamlNode& w : n.get("trajectory").items(1)) {
    w.expect_keys({"t", "q"});
    JointWaypoint wp;
    wp.t = w.get("t").as_number(Range::non_negative());
    check_increasing(w, wp.t, previous != nullptr ? &previous->t : nullptr);
    const YamlNode q = w.get("q");
    if (!q.is_sequence() || q.size() != static_cast<std::size_t>(dof)) {
      const std::string got = q.is_sequence() ? std::to_string(q.size()) : "a non-sequence";
      q.fail("expected " + std::to_string(dof) + " numbers (one per movable joint of '" +
             r.model.name.data() + "'), got " + got);
    }
    for (int j = 0; j < dof; ++j) {
      const YamlNode qj = q[static_cast<std::size_t>(j)];
      const double v = qj.as_number();
      wp.q[j] = v;
      const robot::Joint* joint = joint_of[j];
      if (joint == nullptr) continue;
      const char* unit = joint->type == robot::JointType::kPrismatic ? " m" : " rad";
      // A joint without a range (lower >= upper, e.g. URDF "continuous") has nothing to check.
      if (joint->lower < joint->upper && (v < joint->lower || v > joint->upper)) {
        qj.fail(fmt(v) + unit + " is outside the limits of joint '" + joint->name.data() + "' [" +
                fmt(joint->lower) + ", " + fmt(joint->upper) + "]" + unit);
      }
      // Linear interpolation moves at constant speed per segment; the real arm cannot go faster.
      if (previous != nullptr && joint->velocity_limit > 0.0) {
        const double speed = std::abs(v - previous->q[j]) / (wp.t - previous->t);
        if (speed > joint->velocity_limit * (1.0 + 1e-9)) {
          qj.fail("joint '" + std::string(joint->name.data()) + "' would move at " + fmt(speed) +
                  unit + "/s from the previous waypoint, above its velocity limit " +
                  fmt(joint->velocity_limit) + unit + "/s");
        }
      }
    }
    r.trajectory.push_back(wp);
    previous = &r.trajectory.back();
  }
  return r;
}

IntrinsicsOverride parse_intrinsics(const YamlNode& n) {
  n.expect_keys({"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "width", "height"});
  IntrinsicsOverride o;
  auto integer = [&](std::string_view key, std::optional<int>& out) {
    if (const auto v = n.find(key)) out = static_cast<int>(v->as_integer(1, 16384));
  };
  auto number = [&](std::string_view key, std::optional<double>& out, const Range& range) {
    if (const auto v = n.find(key)) out = v->as_number(range);
  };
  integer("width", o.width);
  integer("height", o.height);
  number("fx", o.fx, Range::positive());
  number("fy", o.fy, Range::positive());
  number("cx", o.cx, Range::any());
  number("cy", o.cy, Range::any());
  number("k1", o.k1, Range::any());
  number("k2", o.k2, Range::any());
  number("p1", o.p1, Range::any());
  number("p2", o.p2, Range::any());
  number("k3", o.k3, Range::any());
  return o;
}

void check_final_intrinsics(const YamlNode& n, const cam::Intrinsics& k) {
  // The principal point of a real lens lies on its sensor.
  if (k.cx < -0.5 || k.cx > k.width - 0.5) {
    n.fail_member("cx", "principal point x " + fmt(k.cx) + " lies outside the image width " +
                            std::to_string(k.width));
  }
  if (k.cy < -0.5 || k.cy > k.height - 0.5) {
    n.fail_member("cy", "principal point y " + fmt(k.cy) + " lies outside the image height " +
                            std::to_string(k.height));
  }
  if (!cam::valid(k)) n.fail("intrinsics do not describe a usable camera");
}

CameraSpec parse_camera(const YamlNode& n, const std::vector<BackgroundBox>& background) {
  n.expect_keys({"id", "type", "position", "look_at", "rpy", "intrinsics", "fps", "level"});
  CameraSpec c;
  c.id = parse_id(n.get("id"));
  c.type = n.get("type").as_enum<cam::SensorType>(
      {{"pmd", cam::SensorType::kPmd}, {"colour", cam::SensorType::kColour}});
  c.position = n.get("position").as_vec3(kCoordinate);
  const auto look = n.find("look_at");
  const auto rpy = n.find("rpy");
  if (look && rpy) n.fail("give exactly one of look_at and rpy, not both");
  if (!look && !rpy) n.fail("missing the orientation: give look_at or rpy");
  if (look) {
    c.look_at = look->as_vec3(kCoordinate);
    if ((*c.look_at - c.position).norm() < 1e-6) look->fail("target equals the camera position");
  } else {
    c.rpy = rpy->as_vec3(kAngle);
  }
  for (const BackgroundBox& b : background) {
    if (b.box.contains(c.position)) {
      n.fail_member("position",
                    "camera is inside background box '" + b.id + "' (it would see nothing)");
    }
  }
  if (const auto in = n.find("intrinsics")) {
    c.intrinsics = parse_intrinsics(*in);
    cam::Intrinsics k =
        (c.type == cam::SensorType::kPmd ? cam::pmd_vision_19k(geo::Pose::Identity())
                                         : cam::colour_firewire(geo::Pose::Identity()))
            .intrinsics;
    c.intrinsics.apply(k);
    check_final_intrinsics(*in, k);
  }
  const YamlNode fps = n.get("fps");
  c.fps = fps.as_number(Range::positive());
  if (c.fps > max_fps(c.type)) {
    fps.fail("must be <= " + config::format_number(max_fps(c.type)) + " (the " + to_string(c.type) +
             " sensor's maximum), got " + config::format_number(c.fps));
  }
  c.level = static_cast<int>(n.get("level").as_integer(0, 5));
  return c;
}

ObjectSpec parse_object(const YamlNode& n) {
  ObjectSpec o;
  o.shape = n.get("shape").as_enum<ObjectShape>({{"box", ObjectShape::kBox},
                                                 {"cylinder", ObjectShape::kCylinder},
                                                 {"sphere", ObjectShape::kSphere},
                                                 {"human", ObjectShape::kHuman}});
  // Size keys depend on the shape: a radius on a box is a mistake, not something to ignore.
  switch (o.shape) {
    case ObjectShape::kBox:
      n.expect_keys({"id", "shape", "size", "path", "albedo", "reflectivity"});
      o.size = n.get("size").as_vec3(kSize);
      o.material = parse_material(n, rgb(0.65, 0.50, 0.30, 0.6f));
      break;
    case ObjectShape::kCylinder:
      n.expect_keys({"id", "shape", "radius", "height", "path", "albedo", "reflectivity"});
      o.radius = n.get("radius").as_number(kSize);
      o.height = n.get("height").as_number(kSize);
      o.material = parse_material(n, rgb(0.5, 0.5, 0.5, 0.5f));
      break;
    case ObjectShape::kSphere:
      n.expect_keys({"id", "shape", "radius", "path", "albedo", "reflectivity"});
      o.radius = n.get("radius").as_number(kSize);
      o.material = parse_material(n, rgb(0.5, 0.5, 0.5, 0.5f));
      break;
    case ObjectShape::kHuman:
      n.expect_keys({"id", "shape", "path", "albedo", "reflectivity"});
      o.radius = kHumanRadius;
      o.height = kHumanHeight;
      o.material = parse_material(n, rgb(0.25, 0.30, 0.50, 0.35f));
      break;
  }
  o.id = parse_id(n.get("id"));
  const double* previous = nullptr;
  for (const YamlNode& w : n.get("path").items(1)) {
    w.expect_keys({"t", "xyz"});
    PathWaypoint p;
    p.t = w.get("t").as_number(Range::non_negative());
    check_increasing(w, p.t, previous);
    p.xyz = w.get("xyz").as_vec3(kCoordinate);
    o.path.push_back(p);
    previous = &o.path.back().t;
  }
  return o;
}

Scenario parse_root(const YamlNode& root, const std::filesystem::path& base_dir) {
  root.expect_keys({"duration_s", "seed", "monitored_volume", "guarded_volumes", "background",
                    "robot", "cameras", "objects"});
  Scenario s;
  s.source = root.source();
  s.base_dir = base_dir;
  s.duration_s = root.get("duration_s").as_number(kDuration);
  s.seed = root.get("seed").as_unsigned();
  const YamlNode mv = root.get("monitored_volume");
  mv.expect_keys({"min", "max"});
  s.monitored_volume = parse_min_max(mv);
  if (const auto gv = root.find("guarded_volumes"))
    s.guarded_volumes = cam::parse_guarded_volumes(*gv, s.monitored_volume);

  if (const auto bg = root.find("background")) {
    for (const YamlNode& b : bg->items()) {
      b.expect_keys({"id", "min", "max", "center", "size", "albedo", "reflectivity", "textured"});
      BackgroundBox box;
      box.id = parse_id(b.get("id"));
      for (const BackgroundBox& other : s.background) {
        if (other.id == box.id) b.fail_member("id", "duplicate background id '" + box.id + "'");
      }
      box.box = parse_box_extent(b);
      box.material = parse_material(b, rgb(0.55, 0.55, 0.55, 0.5f));
      s.background.push_back(std::move(box));
    }
  }

  s.robot = parse_robot(root.get("robot"), base_dir);

  const auto cameras = root.get("cameras").items(1);
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    CameraSpec c = parse_camera(cameras[i], s.background);
    for (std::size_t j = 0; j < s.cameras.size(); ++j) {
      if (s.cameras[j].id == c.id) {
        cameras[i].fail_member(
            "id", "duplicate camera id '" + c.id + "' (also cameras[" + std::to_string(j) + "])");
      }
    }
    s.cameras.push_back(std::move(c));
  }

  if (const auto objects = root.find("objects")) {
    const auto items = objects->items(0, kMaxObjects);
    for (const YamlNode& item : items) {
      ObjectSpec o = parse_object(item);
      for (const ObjectSpec& other : s.objects) {
        if (other.id == o.id) item.fail_member("id", "duplicate object id '" + o.id + "'");
      }
      s.objects.push_back(std::move(o));
    }
  }
  return s;
}

}  // namespace

void IntrinsicsOverride::apply(cam::Intrinsics& in) const {
  if (width) in.width = *width;
  if (height) in.height = *height;
  if (fx) in.fx = *fx;
  if (fy) in.fy = *fy;
  if (cx) in.cx = *cx;
  if (cy) in.cy = *cy;
  if (k1) in.k1 = *k1;
  if (k2) in.k2 = *k2;
  if (p1) in.p1 = *p1;
  if (p2) in.p2 = *p2;
  if (k3) in.k3 = *k3;
}

geo::Pose pose_from_xyz_rpy(const geo::Vec3& xyz, const geo::Vec3& rpy) {
  // URDF convention: fixed axes X, Y, Z, i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
  geo::Pose p = geo::Pose::Identity();
  p.linear() = (Eigen::AngleAxisd(rpy.z(), geo::Vec3::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), geo::Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), geo::Vec3::UnitX()))
                   .toRotationMatrix();
  p.translation() = xyz;
  return p;
}

const char* to_string(cam::SensorType type) {
  return type == cam::SensorType::kPmd ? "pmd" : "colour";
}

const char* to_string(ObjectShape shape) {
  switch (shape) {
    case ObjectShape::kBox:
      return "box";
    case ObjectShape::kCylinder:
      return "cylinder";
    case ObjectShape::kSphere:
      return "sphere";
    case ObjectShape::kHuman:
      return "human";
  }
  return "?";
}

double max_fps(cam::SensorType type) {
  return type == cam::SensorType::kPmd ? kPmdMaxFps : kColourMaxFps;
}

Scenario load_scenario(const std::filesystem::path& path) {
  const YamlNode root = YamlNode::load_file(path.string());
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::absolute(path, ec).parent_path();
  if (ec) dir = path.parent_path();
  return parse_root(root, dir);
}

Scenario parse_scenario(const std::string& text, const std::string& source_name,
                        const std::filesystem::path& base_dir) {
  return parse_root(config::YamlNode::parse(text, source_name), base_dir);
}

cam::Workcell workcell_of(const Scenario& s) {
  return cam::Workcell{s.monitored_volume, s.robot.urdf.string(), s.robot.base_to_world,
                       s.guarded_volumes};
}

}  // namespace vigil::sim
