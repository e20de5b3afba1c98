#include "shared/camera/workcell_digest.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "shared/camera/digest_bytes.hpp"
#include "shared/config/error.hpp"
#include "shared/wire/crc32c.hpp"

namespace vigil::cam {
namespace {

constexpr std::array<char, 4> kTag = {'V', 'W', 'C', '1'};

using digest::put_i64;
using digest::put_u64;
using digest::quantised;

using Box6 = std::array<std::int64_t, 6>;
Box6 box(const geo::Aabb& b) {
  return {quantised(b.min.x()), quantised(b.min.y()), quantised(b.min.z()),
          quantised(b.max.x()), quantised(b.max.y()), quantised(b.max.z())};
}
void put_box(std::vector<std::byte>& out, const Box6& b) {
  for (std::int64_t v : b)
    put_i64(out, v);
}

}  // namespace

std::vector<std::byte> workcell_digest_bytes(const Workcell& w, std::string_view urdf_text) {
  std::vector<std::byte> out;
  out.reserve(4 + 48 + 96 + 8 + urdf_text.size() + 8 + 48 * w.guarded_volumes.size());
  for (char c : kTag)
    out.push_back(static_cast<std::byte>(c));
  put_box(out, box(w.monitored_volume));
  const Eigen::Matrix4d m = w.robot_base.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c)
      put_i64(out, quantised(m(r, c)));
  }
  put_u64(out, urdf_text.size());
  for (char c : urdf_text)
    out.push_back(static_cast<std::byte>(c));
  std::vector<Box6> guards;
  for (const geo::Aabb& g : w.guarded_volumes)
    guards.push_back(box(g));
  std::sort(guards.begin(), guards.end());
  put_u64(out, guards.size());
  for (const Box6& g : guards)
    put_box(out, g);
  return out;
}

std::uint32_t workcell_digest(const Workcell& w, std::string_view urdf_text) {
  const std::uint32_t crc = wire::crc32c(workcell_digest_bytes(w, urdf_text));
  return crc == 0 ? 1u : crc;
}

std::uint32_t workcell_digest(const Workcell& w) {
  std::ifstream in(w.robot_urdf, std::ios::binary);
  if (!in) throw config::Error(w.robot_urdf, 0, "robot_urdf", "cannot be opened");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw config::Error(w.robot_urdf, 0, "robot_urdf", "cannot be read");
  return workcell_digest(w, text);
}

}  // namespace vigil::cam
