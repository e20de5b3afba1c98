// Generating the camera files and the gateway configuration of a HIL run (see run_files.hpp).
#include "hal/sim/hil/runner/run_files.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hal/sim/recorder.hpp"
#include "hal/sim/world.hpp"

namespace vigil::hil {
namespace {

std::string vec3(const geo::Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

std::string matrix(const geo::Pose& p) {
  std::ostringstream s;
  s.precision(17);
  const Eigen::Matrix4d m = p.matrix();
  s << "[";
  for (int r = 0; r < 4; ++r) {
    s << (r ? ", " : "") << "[";
    for (int c = 0; c < 4; ++c)
      s << (c ? ", " : "") << m(r, c);
    s << "]";
  }
  s << "]";
  return s.str();
}

}  // namespace

RunFiles write_run_files(const sim::Scenario& sc, const std::filesystem::path& dir,
                         const std::filesystem::path& camera_board, std::uint16_t gateway_port) {
  std::vector<sim::RecordedCamera> cams;
  for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
    cams.push_back({sc.cameras[i].id, sim::make_camera_model(sc.cameras[i]), sc.cameras[i].level,
                    static_cast<std::uint16_t>(i + 1), 0});
  }
  sim::RecorderOptions ro;
  ro.scenario = sc.source;
  ro.seed = sc.seed;
  ro.workcell = sim::RecordedWorkcell{sc.monitored_volume, std::filesystem::absolute(sc.robot.urdf),
                                      sc.robot.base_to_world, sc.guarded_volumes};
  {
    // Headers only: no frames, so no frame_count (finish() is not called).
    sim::Recorder rec(dir / "cameras", std::move(cams), std::move(ro));
  }
  std::vector<int> levels;
  for (const auto& c : sc.cameras)
    levels.push_back(c.level);
  write_gateway_config(sc, dir, camera_board, gateway_port, levels);
  return {dir / "gateway.yaml", dir / "can.log"};
}

void write_gateway_config(const sim::Scenario& sc, const std::filesystem::path& dir,
                          const std::filesystem::path& camera_board, std::uint16_t gateway_port,
                          const std::vector<int>& levels) {
  const std::filesystem::path path = dir / "gateway.yaml";
  const std::filesystem::path temp = dir / "gateway.yaml.new";
  const std::filesystem::path candump = dir / "can.log";
  std::ofstream g(temp);
  if (!g) throw std::runtime_error(temp.string() + ": cannot write");
  g << "# Written by vigil-hil for this run (gateway/service/gateway_config.hpp).\n"
    << "listen: 127.0.0.1:" << gateway_port << "\n"
    << "node_id: 0\n"
    << "cycle_s: 0.01\n"
    << "workcell:\n"
    << "  monitored_volume: {min: " << vec3(sc.monitored_volume.min)
    << ", max: " << vec3(sc.monitored_volume.max) << "}\n"
    << "  robot_urdf: \"" << std::filesystem::absolute(sc.robot.urdf).string() << "\"\n"
    << "  robot_base: " << matrix(sc.robot.base_to_world) << "\n";
  if (!sc.guarded_volumes.empty()) g << "  guarded_volumes:\n";
  for (const geo::Aabb& b : sc.guarded_volumes)
    g << "    - {min: " << vec3(b.min) << ", max: " << vec3(b.max) << "}\n";
  g << "camera_board: \"" << std::filesystem::absolute(camera_board).string() << "\"\n"
    << "cameras:\n";
  for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
    g << "  - {file: cameras/" << sc.cameras[i].id << "/camera.yaml, level: " << levels.at(i)
      << "}\n";
  }
  // SSM: the parameters of the gateway's reference configuration (tests/gateway/service/configs).
  g << "ssm:\n"
    << "  human_speed_mps: 1.6\n"
    << "  controller_reaction_s: 0.05\n"
    << "  intrusion_distance_m: 0.2\n"
    << "  human_uncertainty_m: 0.05\n"
    << "  robot_uncertainty_m: 0.02\n"
    << "  max_tool_speed_mps: 2.0\n"
    << "  reach_m: 2.0\n"
    << "  stopping:\n"
    << "    - {extension: 0.5, time_s: 0.4, distance_m: 0.45}\n"
    << "    - {extension: 1.0, time_s: 0.5, distance_m: 0.6}\n"
    << "controller:\n"
    << "  transport: slcan\n"
    << "  device: hil-pty\n"
    << "  bitrate: 500000\n"
    << "  candump: \"" << std::filesystem::absolute(candump).string() << "\"\n"
    << "  receive_timeout_s: 0.05\n"
    << "fail_safe:\n"
    << "  camera_silence_periods: 2\n"
    << "  max_invalid_frames: 3\n"
    << "  recovery_s: 1.0\n"
    << "status_period_s: 1.0\n";
  g.close();
  if (!g) throw std::runtime_error(temp.string() + ": write failed");
  std::filesystem::rename(temp, path);
}

}  // namespace vigil::hil
