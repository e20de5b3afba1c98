// The 3D scene of a gateway cycle as JSON (see snapshot.hpp; format: gateway/web/WEB.md).
#include "gateway/service/snapshot.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "gateway/service/json_text.hpp"

namespace vigil::gateway {
namespace {

void put_polytope(JsonText& w, std::span<const geo::Vec3> vs) {
  w.put("[");
  for (std::size_t i = 0; i < vs.size(); ++i) {
    if (i) w.put(",");
    w.vec(vs[i]);
  }
  w.put("]");
}

void put_robot(JsonText& w, const pipeline::SafetyZone* zone) {
  w.put(",\"robot\":[");
  if (zone != nullptr && zone->valid) {
    for (int i = 0; i < zone->count; ++i) {
      const pipeline::ZonePrimitive& p = zone->primitives[static_cast<std::size_t>(i)];
      if (i) w.put(",");
      switch (p.kind) {
        case robot::PrimitiveKind::kCapsule:
          w.put("{\"kind\":\"capsule\",\"link\":%d,\"a\":", p.link);
          w.vec(p.capsule.a);
          w.put(",\"b\":");
          w.vec(p.capsule.b);
          w.put(",\"r\":%.4f}", p.capsule.radius);
          break;
        case robot::PrimitiveKind::kSphere:
          w.put("{\"kind\":\"sphere\",\"link\":%d,\"c\":", p.link);
          w.vec(p.sphere.center);
          w.put(",\"r\":%.4f}", p.sphere.radius);
          break;
        case robot::PrimitiveKind::kBox:
          w.put("{\"kind\":\"box\",\"link\":%d,\"corners\":[", p.link);
          for (int c = 0; c < 8; ++c) {
            const geo::Vec3 s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
            if (c) w.put(",");
            w.vec(p.box.pose * s.cwiseProduct(p.box.half_extents));
          }
          w.put("]}");
          break;
      }
    }
  }
  w.put("]");
}

}  // namespace

SnapshotBuilder::SnapshotBuilder(const GatewayConfig& config, SnapshotOptions options)
    : volume_(config.workcell.monitored_volume),
      guards_(config.workcell.guarded_volumes),
      options_(options),
      scratch_(512, 256) {
  if (options.max_objects == 0 || options.max_clips == 0 || options.buffer_bytes < 1024) {
    throw std::invalid_argument("snapshot: max_objects and max_clips must be > 0, buffer >= 1 KiB");
  }
  buffer_.resize(options.buffer_bytes);
  const std::size_t depth = config.cameras.size() + 1;
  for (std::size_t i = 0; i < depth; ++i)
    stack_.push_back(std::make_unique<geo::FixedPolytope<256, 128>>());
  order_.reserve(config.cameras.size());
  object_vertices_.resize(options.max_objects * 256);
  object_end_.resize(options.max_objects);
}

SnapshotBuilder::~SnapshotBuilder() = default;

void SnapshotBuilder::descend(std::size_t depth, bool has_unknown) {
  const geo::Polytope& cur = *stack_[depth];
  if (depth == order_.size()) {
    if (!has_unknown) return;
    if (objects_ == options_.max_objects) {
      complete_ = false;
      return;
    }
    const std::size_t begin = objects_ == 0 ? 0 : object_end_[objects_ - 1];
    const auto vs = cur.vertices();
    std::copy(vs.begin(), vs.end(), object_vertices_.begin() + static_cast<std::ptrdiff_t>(begin));
    object_end_[objects_++] = begin + vs.size();
    return;
  }
  const geo::Aabb box = cur.bounds();
  for (const fusion::Piece& p : order_[depth]->pieces) {
    if (p.hull == nullptr || !box.intersects(p.bounds)) continue;
    if (clips_ == options_.max_clips || objects_ == options_.max_objects) {
      complete_ = false;
      return;
    }
    ++clips_;
    geo::Polytope& next = *stack_[depth + 1];
    const geo::ClipStatus st = geo::intersect_polytopes(cur, *p.hull, scratch_, next);
    if (st == geo::ClipStatus::kEmpty) continue;
    if (st == geo::ClipStatus::kInvalidInput || next.empty()) {
      complete_ = false;
      continue;
    }
    descend(depth + 1, has_unknown || p.kind == fusion::PieceKind::kUnknown);
  }
}

void SnapshotBuilder::fuse(const Gateway& gw, const CycleReport& r) {
  objects_ = 0;
  clips_ = 0;
  complete_ = true;
  order_.clear();
  const auto occ = gw.occupancies();
  for (std::size_t i = 0; i < occ.size() && i < r.cameras.size(); ++i) {
    if (r.cameras[i].use == fusion::CameraUse::kFused && occ[i].valid && occ[i].level < 5)
      order_.push_back(&occ[i]);
  }
  if (order_.empty()) return;
  // Fewest pieces first: the early levels of the search are the cheap ones.
  std::sort(order_.begin(), order_.end(),
            [](const auto* a, const auto* b) { return a->pieces.size() < b->pieces.size(); });
  stack_[0]->set_aabb(volume_);
  descend(0, false);
}

std::string_view SnapshotBuilder::build(const Gateway& gw, const CycleReport& r,
                                        std::string_view reason, std::uint64_t origin_ns) {
  ++builds_;
  fuse(gw, r);
  JsonText w{std::span<char>(buffer_.data(), buffer_.size())};
  const bool finite = r.has_distance && std::isfinite(r.distance_m);
  w.put("{\"cycle\":%llu,\"t\":%.9f,\"reason\":\"%.*s\",\"state\":\"%s\",\"distance_m\":",
        static_cast<unsigned long long>(r.cycle),
        static_cast<double>(static_cast<std::int64_t>(r.t_ns - origin_ns)) * 1e-9,
        static_cast<int>(reason.size()), reason.data(), to_string(r.state));
  w.number_or_null(r.distance_m, finite);
  w.put(",\"speed_limit\":%.4f,\"source\":\"%s\",\"line\":", r.speed_limit, source_name(r.source));
  if (finite) {
    w.put("{\"robot\":");
    w.vec(r.robot_point);
    w.put(",\"object\":");
    w.vec(r.object_point);
    w.put("}");
  } else {
    w.put("null");
  }
  w.put(",\"volume\":{\"min\":");
  w.vec(volume_.min);
  w.put(",\"max\":");
  w.vec(volume_.max);
  w.put("},\"guards\":[");
  for (std::size_t i = 0; i < guards_.size(); ++i) {
    w.put("%s{\"min\":", i ? "," : "");
    w.vec(guards_[i].min);
    w.put(",\"max\":");
    w.vec(guards_[i].max);
    w.put("}");
  }
  w.put("]");
  put_robot(w, gw.fused_zone());
  w.put(",\"closest\":");
  const geo::Polytope* closest = r.fusion != nullptr ? r.fusion->closest_piece : nullptr;
  if (closest != nullptr && !closest->empty()) {
    put_polytope(w, closest->vertices());
  } else {
    w.put("null");
  }
  if (!w.ok) {
    ++failures_;
    return {};
  }
  // Objects until 256 bytes before the end: the tail always fits.
  const std::span<char> all = w.out;
  w.out = all.first(all.size() - 256);
  w.put(",\"objects\":[");
  std::size_t written = 0;
  for (std::size_t k = 0; k < objects_ && w.ok; ++k) {
    const std::size_t mark = w.n;
    const std::size_t begin = k == 0 ? 0 : object_end_[k - 1];
    if (k) w.put(",");
    put_polytope(
        w, std::span<const geo::Vec3>(object_vertices_.data() + begin, object_end_[k] - begin));
    if (!w.ok) {
      w.n = mark;
      break;
    }
    ++written;
  }
  const bool complete = complete_ && written == objects_;
  w.out = all;
  w.ok = true;
  w.put("],\"objects_complete\":%s,\"fused_cameras\":%zu}", complete ? "true" : "false",
        order_.size());
  if (!w.ok) {
    ++failures_;
    return {};
  }
  if (!complete) ++incomplete_;
  return {buffer_.data(), w.n};
}

const char* SnapshotSelector::select(const CycleReport& r) {
  const char* why = nullptr;
  if (seen_ == 0) why = "first";
  if (why == nullptr && seen_ % every_ == 0) why = "every";
  ++seen_;
  const bool finite = r.has_distance && std::isfinite(r.distance_m);
  if (finite && (!have_minimum_ || r.distance_m <= minimum_ - step_)) {
    if (have_minimum_ && why == nullptr) why = "minimum";
    minimum_ = r.distance_m;
    have_minimum_ = true;
  }
  if (have_state_ && r.state != state_ && why == nullptr) why = "state";
  state_ = r.state;
  have_state_ = true;
  return why;
}

std::unique_ptr<SnapshotLog> SnapshotLog::open(const std::string& path, const GatewayConfig& config,
                                               std::uint64_t every_n, std::uint64_t origin_ns,
                                               std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error = "snapshot log " + path + ": open: " + std::strerror(errno);
    return nullptr;
  }
  return std::unique_ptr<SnapshotLog>(new SnapshotLog(f, config, every_n, origin_ns));
}

SnapshotLog::~SnapshotLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void SnapshotLog::offer(const Gateway& gw, const CycleReport& r) {
  const char* why = selector_.select(r);
  if (why == nullptr) return;
  const std::string_view text = builder_.build(gw, r, why, origin_ns_);
  if (text.empty() || std::fwrite(text.data(), 1, text.size(), file_) != text.size() ||
      std::fputc('\n', file_) == EOF) {
    ++errors_;
    return;
  }
  ++lines_;
}

void SnapshotLog::flush() {
  std::fflush(file_);
}

}  // namespace vigil::gateway
