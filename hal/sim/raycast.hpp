#pragma once
// Ray casting against the scene's solid primitives (oriented box, capped cylinder, sphere,
// capsule), and the screen-space bounds that let the renderers test a primitive only where it
// can appear. Every pixel ray of a camera starts at its focal point, so a primitive is
// "prepared" once per origin (all origin-dependent terms precomputed) and then intersected
// with many directions at a few multiplies each. Allocation-free.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "hal/sim/scene.hpp"
#include "shared/camera/camera_model.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::sim {

// A primitive's geometry relative to one ray origin, plus the material the renderers need.
struct PreparedPrimitive {
  ShapeKind kind = ShapeKind::kSphere;
  bool origin_inside = false;  // the origin lies in the (closed) solid: every ray hits at t = 0
  // Sphere: origin - centre. Capsule: origin - a. Box, cylinder: origin in the local frame.
  geo::Vec3 o = geo::Vec3::Zero();
  geo::Vec3 axis = geo::Vec3::Zero();          // capsule: b - a
  geo::Mat3 to_local = geo::Mat3::Identity();  // box, cylinder: world -> local rotation
  geo::Vec3 half = geo::Vec3::Zero();          // box: half extents; cylinder: (r, r, half height)
  double radius = 0.0;                         // sphere, capsule, cylinder
  double inv_radius = 0.0;                     // 1 / radius (0 for a zero radius)
  double inv_axis2 = 0.0;                      // capsule: 1 / |b - a|^2 (0 when degenerate)
  std::array<double, 4> k{};                   // origin-dependent constants per kind (raycast.cpp)
  // Material, copied so that prepared statics outlive the Scene they came from.
  std::uint16_t truth_id = kTruthBackground;
  std::array<std::uint8_t, 3> albedo{128, 128, 128};
  float reflectivity = 0.5f;
  bool textured = false;
};

// Precomputes `p` for rays from `origin`. Throws std::invalid_argument when the geometry is not
// finite, a size is negative, or a pose's rotation is not orthonormal.
PreparedPrimitive prepare(const ScenePrimitive& p, const geo::Vec3& origin);

// prepare() for each of a scene's static primitives (start-up only: allocates). Errors name the
// primitive: "static_primitives[i]: ...".
std::vector<PreparedPrimitive> prepare_statics(std::span<const ScenePrimitive> prims,
                                               const geo::Vec3& origin);

// Distance t >= 0 along the unit direction `dir` to the first surface point of the solid;
// +infinity on a miss; 0 when the origin is inside the solid (the view is blocked).
double hit_distance(const PreparedPrimitive& p, const geo::Vec3& dir);

// Inclusive pixel rectangle; empty when x1 < x0 or y1 < y0.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool empty() const { return x1 < x0 || y1 < y0; }
  bool contains(int x, int y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

// Primitive-major batch cast (z-buffer update) over the pixels of rect r of a row-major image
// `width` wide: where p's hit along rays[i] is closer than depth[i], sets depth[i] = t and
// ids[i] = id. Spans are indexed by pixel; the caller guarantees r lies inside the image.
void cast_rect(const PreparedPrimitive& p, std::uint16_t id, const PixelRect& r, int width,
               std::span<const geo::Vec3> rays, std::span<float> depth,
               std::span<std::uint16_t> ids);

// Hit point relative to the primitive (sphere: from the centre; capsule: from a; box, cylinder:
// in the local frame): the frame in which texture and normal are evaluated.
geo::Vec3 local_point(const PreparedPrimitive& p, const geo::Vec3& dir, double t);

// Outward unit surface normal in the local frame at local point `q` (on the surface); for a
// sphere and a capsule the local frame is world-aligned.
geo::Vec3 local_normal(const PreparedPrimitive& p, const geo::Vec3& q);

// Outward unit world normal at the hit t along dir; -dir when the origin is inside (t == 0).
geo::Vec3 surface_normal(const PreparedPrimitive& p, const geo::Vec3& dir, double t);

struct RayHit {
  double t = 0.0;                         // metres along the normalised direction
  geo::Vec3 normal = geo::Vec3::UnitZ();  // outward world normal (-dir when starting inside)
};

// One-off ray cast (prepare + hit_distance + surface_normal). `dir` need not be unit; t is in
// metres along the normalised direction. nullopt on a miss. Throws std::invalid_argument for a
// zero or non-finite direction and for invalid geometry.
std::optional<RayHit> raycast(const ScenePrimitive& p, const geo::Vec3& origin,
                              const geo::Vec3& dir);

// Screen-space bounds of primitives for one camera: the rectangle of pixels whose rays can hit
// a primitive. Projects the corners of a tight bounding box (the projection of a convex solid
// lies in the convex hull of its bounding box's projected corners; a sphere wholly in front is
// bounded exactly by its tangent planes); a box straddling or behind the camera plane gives
// the whole image (straddling) or nothing (wholly behind).
class ScreenBounds {
 public:
  explicit ScreenBounds(const cam::CameraModel& cam);

  // Pixels whose centre ray, or any ray within `pad_px` pixels of it, can hit p. With lens
  // distortion the rectangle's boundary is mapped through the model at several points and the
  // result widened by 2 px (conservative for any smooth calibration inside the image).
  PixelRect rect(const ScenePrimitive& p, int pad_px) const;
  PixelRect rect_full() const { return PixelRect{0, 0, k_.width - 1, k_.height - 1}; }

 private:
  cam::Intrinsics k_;
  geo::Pose world_to_camera_;
  bool distorted_ = false;
  // Normalised-plane bounds of every pixel ray (x/z, y/z), used to clip before distorting.
  double u_min_ = 0, u_max_ = 0, v_min_ = 0, v_max_ = 0;
};

// The dynamic primitives of one frame prepared for one camera, with their screen rectangles.
// Lives on the stack of a renderer's render() (about 30 KB): fixed capacity, no heap.
inline constexpr std::size_t kMaxDynamicPrimitives = 128;

struct FramePrimitives {
  std::array<PreparedPrimitive, kMaxDynamicPrimitives> prim;
  std::array<PixelRect, kMaxDynamicPrimitives> rect;
  std::size_t count = 0;

  // Prepares `prims` for rays from `origin`, bounded by `bounds` widened by pad_px. Throws
  // std::invalid_argument beyond kMaxDynamicPrimitives or for invalid geometry (naming the
  // primitive's index). Primitives that no pixel can see are dropped.
  void build(std::span<const ScenePrimitive> prims, const geo::Vec3& origin,
             const ScreenBounds& bounds, int pad_px);
};

// The subset of a FramePrimitives whose rectangle covers one image row, and the union of their
// column ranges (x1 < x0 when none).
struct RowPrimitives {
  std::array<std::uint16_t, kMaxDynamicPrimitives> index{};
  std::size_t count = 0;
  int x0 = 0, x1 = -1;

  void build(const FramePrimitives& f, int y);
};

}  // namespace vigil::sim
