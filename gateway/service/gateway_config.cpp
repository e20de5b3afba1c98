// Reading the gateway configuration (see gateway_config.hpp).
#include "gateway/service/gateway_config.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string_view>

#include "shared/camera/workcell_digest.hpp"
#include "shared/config/error.hpp"
#include "shared/config/yaml_reader.hpp"

namespace vigil::gateway {
namespace {

using config::Range;
using config::YamlNode;

// The bit rates an SLCAN adapter can select (S0..S8).
constexpr std::uint32_t kBitrates[] = {10000,  20000,  50000,  100000, 125000,
                                       250000, 500000, 800000, 1000000};

std::string resolve(const std::string& directory, const std::string& file) {
  std::filesystem::path p(file);
  if (p.is_relative()) p = std::filesystem::path(directory.empty() ? "." : directory) / p;
  return p.lexically_normal().string();
}

hal::UdpEndpoint parse_listen(const YamlNode& n) {
  std::string error;
  const auto e = hal::parse_endpoint(n.as_string(), "listen", hal::PortRule::kLocal, error);
  if (!e) n.fail(error);
  return *e;
}

GatewayCamera parse_camera(const YamlNode& n, const std::string& directory,
                           const board::BoardConfig& default_board) {
  n.expect_keys({"file", "level", "board", "learn_background_at_start"});
  const YamlNode f = n.get("file");
  const std::string path = resolve(directory, f.as_string());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) f.fail("camera file not found: " + path);
  GatewayCamera c;
  c.file = cam::load_camera_file(path);
  c.level = c.file.level;
  if (const auto l = n.find("level")) c.level = static_cast<int>(l->as_integer(0, 5));
  c.learn_background_at_start = n.bool_or("learn_background_at_start", false);
  std::optional<board::BoardConfig> own;
  if (const auto b = n.find("board")) own = board::load_board(resolve(directory, b->as_string()));
  const board::BoardConfig& brd = own ? *own : default_board;
  c.capacity = brd.capacities(c.file.model.type);
  c.max_datagram = brd.max_datagram;
  return c;
}

bool same_box(const geo::Aabb& a, const geo::Aabb& b) {
  return (a.min - b.min).cwiseAbs().maxCoeff() <= 1e-9 &&
         (a.max - b.max).cwiseAbs().maxCoeff() <= 1e-9;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec) && !ec)
    return true;
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  if (!fa || !fb) return false;
  return std::equal(std::istreambuf_iterator<char>(fa), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(fb), std::istreambuf_iterator<char>());
}

// A camera file's own workcell is what its pipeline cuts its pieces to, renders the robot from
// and leaves out at level 5; it must be the gateway's. A smaller monitored volume, another robot
// or base, or a guard the gateway lacks would make the camera's pieces or distance disagree with
// the fusion's, silently. The guards as a set: their order does not matter.
void check_same_workcell(const YamlNode& entry, const GatewayCamera& c, const cam::Workcell& w,
                         std::uint32_t digest) {
  if (!c.file.workcell) {
    entry.fail_member("file", c.file.path +
                                  ": no workcell block (the gateway checks that the camera's is "
                                  "its own)");
  }
  const cam::Workcell& cw = *c.file.workcell;
  const auto differs = [&](const char* key) {
    entry.fail_member(
        "file", c.file.path + ": workcell." + key + " differs from the gateway's workcell." + key);
  };
  if (!same_box(cw.monitored_volume, w.monitored_volume)) differs("monitored_volume");
  if ((cw.robot_base.matrix() - w.robot_base.matrix()).cwiseAbs().maxCoeff() > 1e-9)
    differs("robot_base");
  if (!same_file(cw.robot_urdf, w.robot_urdf)) differs("robot_urdf");
  bool same_guards = cw.guarded_volumes.size() == w.guarded_volumes.size();
  const auto within = [](const std::vector<geo::Aabb>& from, const std::vector<geo::Aabb>& in) {
    return std::all_of(from.begin(), from.end(), [&](const geo::Aabb& a) {
      return std::any_of(in.begin(), in.end(), [&](const geo::Aabb& b) { return same_box(a, b); });
    });
  };
  same_guards = same_guards && within(cw.guarded_volumes, w.guarded_volumes) &&
                within(w.guarded_volumes, cw.guarded_volumes);
  if (!same_guards) differs("guarded_volumes");
  // What the camera will send (PROTOCOL.md 5.5.1) is compared exactly: values within the
  // tolerance above that round to another micrometre, or a guard listed twice, would stop the
  // robot at run time instead of here.
  if (cam::workcell_digest(cw) != digest) {
    entry.fail_member("file", c.file.path +
                                  ": the workcell's digest (PROTOCOL.md 5.5.1) differs from the "
                                  "gateway's: write its values exactly as the gateway's");
  }
}

ControllerConfig parse_controller(const YamlNode& n, const std::string& directory) {
  n.expect_keys({"transport", "device", "bitrate", "candump", "receive_timeout_s"});
  ControllerConfig c;
  c.transport =
      n.get("transport")
          .as_enum<Transport>({{"slcan", Transport::kSlcan}, {"socketcan", Transport::kSocketCan}});
  c.device = n.get("device").as_string();
  if (c.device.empty()) n.fail_member("device", "expected a tty path or CAN interface name");
  if (const auto b = n.find("bitrate")) {
    c.bitrate = static_cast<std::uint32_t>(b->as_integer(1, 1000000));
    bool known = false;
    for (std::uint32_t k : kBitrates)
      known = known || k == c.bitrate;
    if (!known) {
      b->fail(
          "not a CAN bit rate an SLCAN adapter selects (10000, 20000, 50000, 100000, "
          "125000, 250000, 500000, 800000, 1000000)");
    }
  }
  if (const auto d = n.find("candump")) c.candump = resolve(directory, d->as_string());
  c.receive_timeout_s = n.number_or("receive_timeout_s", c.receive_timeout_s, Range::positive());
  return c;
}

FailSafeConfig parse_fail_safe(const YamlNode& n) {
  n.expect_keys({"camera_silence_periods", "max_invalid_frames", "recovery_s"});
  FailSafeConfig f;
  f.camera_silence_periods =
      n.number_or("camera_silence_periods", f.camera_silence_periods, Range::closed(1.0, 100.0));
  if (const auto m = n.find("max_invalid_frames")) {
    f.max_invalid_frames = static_cast<int>(m->as_integer(1, 1000));
  }
  f.recovery_s = n.number_or("recovery_s", f.recovery_s, Range::non_negative());
  return f;
}

GatewayConfig from_root(const YamlNode& root, const std::string& source_name,
                        const std::string& directory) {
  root.expect_keys({"listen", "node_id", "cycle_s", "workcell", "camera_board", "cameras", "ssm",
                    "controller", "fail_safe", "status_period_s"});
  GatewayConfig g;
  g.path = source_name;
  g.listen = parse_listen(root.get("listen"));
  if (const auto id = root.find("node_id")) {
    g.node_id = static_cast<std::uint16_t>(id->as_integer(0, 0xFFFE));
  }
  g.cycle_s = root.number_or("cycle_s", g.cycle_s, Range::closed(0.001, 1.0));
  g.workcell = cam::parse_workcell(root.get("workcell"), directory);
  g.workcell_digest = cam::workcell_digest(g.workcell);
  const YamlNode board_key = root.get("camera_board");
  g.camera_board = resolve(directory, board_key.as_string());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(g.camera_board, ec)) {
    board_key.fail("board file not found: " + g.camera_board);
  }
  const board::BoardConfig default_board = board::load_board(g.camera_board);
  const YamlNode cams = root.get("cameras");
  for (const YamlNode& c : cams.items(1, 64)) {
    GatewayCamera cam = parse_camera(c, directory, default_board);
    check_same_workcell(c, cam, g.workcell, g.workcell_digest);
    if (cam.file.node_id == g.node_id) {
      c.fail_member("file", "camera node_id " + std::to_string(cam.file.node_id) +
                                " is the gateway's node_id");
    }
    for (const GatewayCamera& other : g.cameras) {
      if (other.file.node_id == cam.file.node_id) {
        c.fail_member("file", "node_id " + std::to_string(cam.file.node_id) + " of " +
                                  cam.file.path + " is already used by " + other.file.path);
      }
    }
    g.cameras.push_back(std::move(cam));
  }
  g.ssm = ssm::load_ssm_parameters(root.get("ssm"));
  g.controller = parse_controller(root.get("controller"), directory);
  if (const auto f = root.find("fail_safe")) g.fail_safe = parse_fail_safe(*f);
  g.status_period_s = root.number_or("status_period_s", g.status_period_s, Range::positive());
  return g;
}

}  // namespace

GatewayConfig parse_gateway_config(const std::string& text, const std::string& source_name,
                                   const std::string& directory) {
  return from_root(YamlNode::parse(text, source_name), source_name, directory);
}

GatewayConfig load_gateway_config(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return from_root(YamlNode::load_file(path), path, dir.empty() ? "." : dir);
}

}  // namespace vigil::gateway
