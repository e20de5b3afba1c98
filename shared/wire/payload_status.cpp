#include "shared/wire/payload_status.hpp"

#include <cmath>
#include <limits>

namespace vigil::wire {
namespace {

bool finite(const Point3f& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool valid_distance(const MinimumDistance& d) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const bool none = (d.flags & distance_flag::kNoObject) != 0;
  const bool no_detected = (d.flags & distance_flag::kNoDetectedObject) != 0;
  const bool distance_ok =
      none ? d.distance == kInf : std::isfinite(d.distance) && d.distance >= 0.0f;
  // The detected minimum is one of the objects the overall minimum was taken over; when unseen
  // space is not the closest, it is the overall minimum itself.
  const bool unseen = (d.flags & distance_flag::kUnseenSpaceClosest) != 0;
  const bool detected_ok = no_detected ? d.detected_distance == kInf && (none || unseen)
                                       : std::isfinite(d.detected_distance) && !none &&
                                             d.detected_distance >= d.distance &&
                                             (unseen || (d.detected_distance == d.distance &&
                                                         d.detected_point == d.object_point));
  return distance_ok && detected_ok && finite(d.robot_point) && finite(d.object_point) &&
         finite(d.detected_point);
}

void write_point(ByteWriter& w, const Point3f& p) {
  w.f32(p.x);
  w.f32(p.y);
  w.f32(p.z);
}
Point3f read_point(ByteReader& r) {
  Point3f p;
  p.x = r.f32();
  p.y = r.f32();
  p.z = r.f32();
  return p;
}

Error finish(const ByteReader& r) {
  if (!r.ok()) return Error::kTruncated;
  return r.remaining() != 0 ? Error::kTrailingBytes : Error::kOk;
}

}  // namespace

Result<std::size_t> encode_minimum_distance(const MinimumDistance& d, std::span<std::byte> out) {
  if (!valid_frame_info(d.frame) || (d.flags & ~distance_flag::kDefined) != 0 ||
      !valid_distance(d)) {
    return {0, Error::kBadArgument};
  }
  ByteWriter w(out);
  write_frame_info(w, d.frame);
  w.f32(d.distance);
  write_point(w, d.robot_point);
  write_point(w, d.object_point);
  w.u16(d.flags);
  w.u16(d.object_count);
  w.f32(d.detected_distance);
  write_point(w, d.detected_point);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Error decode_minimum_distance(std::span<const std::byte> payload, MinimumDistance& out) {
  ByteReader r(payload);
  MinimumDistance d;
  if (Error e = read_frame_info(r, d.frame); e != Error::kOk) return e;
  d.distance = r.f32();
  d.robot_point = read_point(r);
  d.object_point = read_point(r);
  d.flags = r.u16();
  d.object_count = r.u16();
  d.detected_distance = r.f32();
  d.detected_point = read_point(r);
  if (Error e = finish(r); e != Error::kOk) return e;
  if ((d.flags & ~distance_flag::kDefined) != 0) return Error::kReservedNonZero;
  if (!valid_distance(d)) return Error::kBadValue;
  out = d;
  return Error::kOk;
}

Result<std::size_t> encode_camera_status(const CameraStatus& s, std::span<std::byte> out) {
  if (s.level > kMaxLevel || !valid_camera_kind(static_cast<std::uint8_t>(s.camera)) ||
      (s.flags & ~status_flag::kDefined) != 0 ||
      (s.calibration_digest != 0 && s.workcell_digest == 0)) {
    return {0, Error::kBadArgument};
  }
  ByteWriter w(out);
  w.u8(s.level);
  w.u8(static_cast<std::uint8_t>(s.camera));
  w.u16(s.flags);
  w.u32(s.config_id);
  w.u32(s.frames_captured);
  w.u32(s.frames_dropped);
  w.u32(s.overflow_count);
  w.u32(s.robot_state_sequence);
  w.u32(s.wire_faults);
  w.u32(s.cycle_time_us);
  if (s.workcell_digest != 0) w.u32(s.workcell_digest);  // canonical: no digest, no field
  if (s.calibration_digest != 0) w.u32(s.calibration_digest);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Error decode_camera_status(std::span<const std::byte> payload, CameraStatus& out) {
  ByteReader r(payload);
  CameraStatus s;
  s.level = r.u8();
  const std::uint8_t kind = r.u8();
  s.flags = r.u16();
  s.config_id = r.u32();
  s.frames_captured = r.u32();
  s.frames_dropped = r.u32();
  s.overflow_count = r.u32();
  s.robot_state_sequence = r.u32();
  s.wire_faults = r.u32();
  s.cycle_time_us = r.u32();
  // Revision 3 ends here (no digest); revision 4 adds a non-zero workcell digest, revision 5 a
  // non-zero calibration digest after it.
  const bool digest = r.ok() && r.remaining() != 0;
  if (digest) s.workcell_digest = r.u32();
  const bool calibration = r.ok() && r.remaining() != 0;
  if (calibration) s.calibration_digest = r.u32();
  if (Error e = finish(r); e != Error::kOk) return e;
  if ((s.flags & ~status_flag::kDefined) != 0) return Error::kReservedNonZero;
  if (s.level > kMaxLevel || !valid_camera_kind(kind)) return Error::kBadValue;
  if (digest && s.workcell_digest == 0) return Error::kBadValue;
  if (calibration && s.calibration_digest == 0) return Error::kBadValue;
  s.camera = static_cast<CameraKind>(kind);
  out = s;
  return Error::kOk;
}

}  // namespace vigil::wire
