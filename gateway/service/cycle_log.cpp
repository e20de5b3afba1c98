// JSON Lines record of each gateway cycle (see cycle_log.hpp).
#include "gateway/service/cycle_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

#include "gateway/service/json_text.hpp"

namespace vigil::gateway {
namespace {

double ms(std::uint64_t ns) {
  return static_cast<double>(ns) * 1e-6;
}

}  // namespace

std::size_t format_cycle_json(const CycleReport& r, std::span<char> out, std::uint64_t origin_ns) {
  JsonText w{out};
  const auto since = [origin_ns](std::uint64_t ns) {
    return static_cast<double>(static_cast<std::int64_t>(ns - origin_ns)) * 1e-9;
  };
  const bool finite = r.has_distance && std::isfinite(r.distance_m);
  w.put("{\"cycle\":%llu,\"t\":%.9f", static_cast<unsigned long long>(r.cycle), since(r.t_ns));
  w.field_number_or_null("capture_t", r.capture_ns != 0, since(r.capture_ns));
  w.field_number_or_null("distance_m", finite, r.distance_m);
  w.field_number_or_null("distance_at_send_m", finite, r.distance_at_send_m);
  w.put(",\"no_object\":%s", r.has_distance && !std::isfinite(r.distance_m) ? "true" : "false");
  w.put(",\"speed_limit\":%.4f,\"max_tool_speed_mps\":%.4f,\"state\":\"%s\"", r.speed_limit,
        r.max_tool_speed_mps, to_string(r.state));
  w.put(",\"faults\":\"");
  bool first = true;
  for (int i = 0; i < 32; ++i) {
    if ((r.faults & (1u << i)) == 0) continue;
    w.put("%s%s", first ? "" : "+", fault_name(i));
    first = false;
  }
  w.put("\"");
  w.put(",\"latency_ms\":%.3f,\"source\":\"%s\"", ms(r.latency_ns), source_name(r.source));
  if (r.source == fusion::Source::kLevel5) {
    w.put(",\"source_camera\":%u", r.source_camera);
  } else {
    w.put(",\"source_camera\":null");
  }
  w.field_vec("robot_point", r.robot_point);
  w.field_vec("object_point", r.object_point);
  w.put(",\"shadow_beyond_robot_m3\":%.4f",
        std::isfinite(r.shadow_beyond_robot_m3) ? r.shadow_beyond_robot_m3 : -1.0);
  const std::string_view mode = r.controller_ok ? ctl::to_string(r.controller.mode) : "lost";
  w.put(",\"controller\":\"%.*s\",\"joint_age_ms\":%.3f,\"cycle_us\":%.1f",
        static_cast<int>(mode.size()), mode.data(), ms(r.joint_age_ns),
        static_cast<double>(r.cycle_ns) * 1e-3);
  w.put(",\"steps_us\":{");
  for (std::size_t i = 0; i < r.step_ns.size(); ++i) {
    w.put("%s\"%s\":%.1f", i ? "," : "", kCycleStepNames[i],
          static_cast<double>(r.step_ns[i]) * 1e-3);
  }
  w.put("},\"cameras\":[");
  for (std::size_t i = 0; i < r.cameras.size(); ++i) {
    const CameraCycleStatus& c = r.cameras[i];
    w.put("%s{\"id\":%u,\"level\":%d,\"state\":\"%s\",\"age_ms\":%.3f,\"use\":\"%s\"", i ? "," : "",
          c.node_id, c.level, camera_state(c), ms(c.age_ns), fusion::to_string(c.use));
    if (c.has_closest) {
      w.put(",\"closest\":\"%s\"", fusion::to_string(c.closest_kind));
    } else {
      w.put(",\"closest\":null");
    }
    w.put(",\"rejected\":%llu,\"lost\":%llu}", static_cast<unsigned long long>(c.rejected),
          static_cast<unsigned long long>(c.lost));
  }
  w.put("]}");
  return w.ok ? w.n : 0;
}

std::unique_ptr<CycleLog> CycleLog::open(const std::string& path, std::string& error,
                                         std::size_t cameras, std::uint64_t origin_ns) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error = "cycle log " + path + ": open: " + std::strerror(errno);
    return nullptr;
  }
  return std::unique_ptr<CycleLog>(new CycleLog(f, cameras, origin_ns));
}

CycleLog::~CycleLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void CycleLog::write(const CycleReport& r) {
  const std::size_t n =
      format_cycle_json(r, std::span<char>(buffer_.data(), buffer_.size() - 1), origin_ns_);
  if (n == 0) {
    ++errors_;
    return;
  }
  buffer_[n] = '\n';
  if (std::fwrite(buffer_.data(), 1, n + 1, file_) != n + 1) {
    ++errors_;
    return;
  }
  ++lines_;
}

void CycleLog::flush() {
  std::fflush(file_);
}

}  // namespace vigil::gateway
