#include "shared/wire/payload_control.hpp"

#include <cmath>

#include "shared/wire/payload_status.hpp"

namespace vigil::wire {
namespace {

Error finish(const ByteReader& r) {
  if (!r.ok()) return Error::kTruncated;
  return r.remaining() != 0 ? Error::kTrailingBytes : Error::kOk;
}

bool nonneg(float v) {
  return std::isfinite(v) && v >= 0.0f;
}

bool valid_configuration(const Configuration& c) {
  return c.config_id != 0 && c.level <= kMaxLevel && std::isfinite(c.depth_noise_factor) &&
         c.depth_noise_factor > 0.0f && nonneg(c.depth_min_margin_m) &&
         nonneg(c.colour_threshold) && nonneg(c.safety_margin_m);
}

}  // namespace

std::size_t robot_state_size(std::size_t joints) {
  return kRobotStatePrefixSize + 8 * joints;
}

Result<std::size_t> encode_robot_state(const RobotStateInfo& info, std::span<const double> joints,
                                       std::span<std::byte> out) {
  if (joints.empty() || joints.size() > kMaxJointsOnWire) return {0, Error::kBadArgument};
  for (double q : joints) {
    if (!std::isfinite(q)) return {0, Error::kBadArgument};
  }
  ByteWriter w(out);
  w.u64(info.measured_ns);
  w.u32(info.sequence);
  w.u8(static_cast<std::uint8_t>(joints.size()));
  w.zeros(3);
  for (double q : joints)
    w.f64(q);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Error detail::decode_robot_state(std::span<const std::byte> payload, const Limits& limits,
                                 RobotStateInfo& info, std::span<double> joints, bool copy) {
  ByteReader r(payload);
  RobotStateInfo h;
  h.measured_ns = r.u64();
  h.sequence = r.u32();
  h.joint_count = r.u8();
  const std::uint8_t reserved8 = r.u8();
  const std::uint16_t reserved16 = r.u16();
  if (!r.ok()) return Error::kTruncated;
  if (reserved8 != 0 || reserved16 != 0) return Error::kReservedNonZero;
  if (h.joint_count == 0) return Error::kBadValue;
  if (h.joint_count > limits.max_joints || (copy && h.joint_count > joints.size())) {
    return Error::kCapacity;
  }
  const std::span<const std::byte> values = r.bytes(8 * std::size_t{h.joint_count});
  if (Error e = finish(r); e != Error::kOk) return e;
  for (std::size_t i = 0; i < h.joint_count; ++i) {
    const double q = load_f64(values.data() + 8 * i);
    if (!std::isfinite(q)) return Error::kBadValue;
    if (copy) joints[i] = q;
  }
  info = h;
  return Error::kOk;
}

Error decode_robot_state(std::span<const std::byte> payload, const Limits& limits,
                         RobotStateInfo& info, std::span<double> joints) {
  return detail::decode_robot_state(payload, limits, info, joints, true);
}

Result<std::size_t> encode_configuration(const Configuration& c, std::span<std::byte> out) {
  if (!valid_configuration(c)) return {0, Error::kBadArgument};
  ByteWriter w(out);
  w.u32(c.config_id);
  w.u8(c.level);
  w.zeros(3);
  w.f32(c.depth_noise_factor);
  w.f32(c.depth_min_margin_m);
  w.f32(c.colour_threshold);
  w.u32(c.min_object_pixels);
  w.f32(c.safety_margin_m);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Error decode_configuration(std::span<const std::byte> payload, Configuration& out) {
  ByteReader r(payload);
  Configuration c;
  c.config_id = r.u32();
  c.level = r.u8();
  const std::uint8_t reserved8 = r.u8();
  const std::uint16_t reserved16 = r.u16();
  c.depth_noise_factor = r.f32();
  c.depth_min_margin_m = r.f32();
  c.colour_threshold = r.f32();
  c.min_object_pixels = r.u32();
  c.safety_margin_m = r.f32();
  if (Error e = finish(r); e != Error::kOk) return e;
  if (reserved8 != 0 || reserved16 != 0) return Error::kReservedNonZero;
  if (!valid_configuration(c)) return Error::kBadValue;
  out = c;
  return Error::kOk;
}

Result<std::size_t> encode_time_reference(const TimeReference& t, std::span<std::byte> out) {
  ByteWriter w(out);
  w.u64(t.reference_ns);
  w.u32(t.time_base_id);
  w.u32(t.uncertainty_ns);
  if (!w.ok()) return {0, Error::kNoSpace};
  return {w.size(), Error::kOk};
}

Error decode_time_reference(std::span<const std::byte> payload, TimeReference& out) {
  ByteReader r(payload);
  TimeReference t;
  t.reference_ns = r.u64();
  t.time_base_id = r.u32();
  t.uncertainty_ns = r.u32();
  if (Error e = finish(r); e != Error::kOk) return e;
  out = t;
  return Error::kOk;
}

}  // namespace vigil::wire
