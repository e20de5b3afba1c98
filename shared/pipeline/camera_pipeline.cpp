#include "shared/pipeline/camera_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "shared/pipeline/blind_layer.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/guarded_distance.hpp"
#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/lift.hpp"
#include "shared/pipeline/object_summary.hpp"
#include "shared/pipeline/robot_render.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "shared/pipeline/unseen_mask.hpp"
#include "shared/pipeline/unseen_space.hpp"
#include "shared/timing/steady_ns.hpp"

namespace vigil::pipeline {

namespace {

using timing::steady_ns;

bool finite_nonneg(float v) {
  return std::isfinite(v) && v >= 0.0f;
}

bool valid_settings(const PipelineSettings& s) {
  return s.level >= 0 && s.level <= 5 && finite_nonneg(s.depth_k_sigma) &&
         s.depth_k_sigma <= 1e3f && finite_nonneg(s.depth_min_margin_m) &&
         s.depth_min_margin_m <= 10.0f && finite_nonneg(s.colour_min_margin_dn) &&
         s.colour_min_margin_dn <= 255.0f && s.min_object_pixels >= 1 &&
         s.min_object_pixels <= 1 << 20 && finite_nonneg(s.surface_margin_m) &&
         s.surface_margin_m <= 10.0f && finite_nonneg(s.safety_margin_m) &&
         s.safety_margin_m <= 10.0f;
}

// Times one stage into result.stage_ns.
class StageTimer {
 public:
  explicit StageTimer(FrameResult& r) : r_(r), t_(steady_ns()) {}
  void lap(Stage s) {
    const std::uint64_t now = steady_ns();
    r_.stage_ns[static_cast<std::size_t>(s)] = now - t_;
    t_ = now;
  }

 private:
  FrameResult& r_;
  std::uint64_t t_;
};

}  // namespace

struct CameraPipeline::Impl {
  struct ObjectRecord {
    const Component* component = nullptr;
    wire::ObjectKind kind = wire::ObjectKind::kDetected;
    ObjectSummary summary;
  };

  Impl(const cam::CameraModel& cam, const robot::KinematicModel& rob, const geo::Aabb& volume,
       const PipelineCapacity& cap, const PipelineSettings& s, std::span<const geo::Aabb> guards)
      : camera(cam),
        robot_model(rob),
        monitored(volume),
        capacity(cap),
        settings(s),
        depth(cam.type == cam::SensorType::kPmd),
        width(cam.intrinsics.width),
        height(cam.intrinsics.height),
        pixel_count(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
        detected(LabellingCapacity{width, height, cap.max_objects, cap.max_pixels_per_object,
                                   cap.max_hull_vertices}),
        unseen(LabellingCapacity{width, height, cap.max_unseen_objects, cap.max_pixels_per_object,
                                 cap.max_hull_vertices}),
        robot_parts(LabellingCapacity{width, height, cap.max_objects, 1, cap.max_hull_vertices}),
        rays(cam, volume),
        cones(cam, volume, cap.max_hull_vertices),
        // The robot's rendered silhouette grows by what the segmentation adds at its border
        // (pixel footprints, the closing; colour: the 2x2 Bayer quads), so that the fringe the
        // segmentation puts around the robot is robot, not unknown (robot_render.hpp).
        renderer(cam, recommended_cover_px(cam.type, MorphologyOptions{})),
        outside(cam, volume) {
    classes.assign(pixel_count, kInvalid);
    robot_range.assign(pixel_count, std::numeric_limits<float>::infinity());
    robot_mask.assign(pixel_count, 0);
    robot_unmeasured.assign(pixel_count, 0);
    unseen_pixels.assign(pixel_count, 0);
    no_components.ok = true;
    // Detected objects, unseen regions, robot parts (level 5).
    const std::size_t max_entries = 2 * static_cast<std::size_t>(cap.max_objects) +
                                    static_cast<std::size_t>(cap.max_unseen_objects) +
                                    kMaxOutsidePieces;
    entries.resize(max_entries);
    records.resize(max_entries);
    // Every pixel is in at most one object; a reduced object lists its silhouette corners.
    const std::size_t corners = static_cast<std::size_t>(cap.max_hull_vertices) + 4;
    samples.resize(std::max(pixel_count, max_entries * corners));
    sample_amplitude.resize(samples.size());
    points.resize(2 * samples.size());
    const std::size_t vcap = cone_vertex_capacity(cap.max_hull_vertices);
    const std::size_t pcap = cone_plane_capacity(cap.max_hull_vertices);
    // Cones: one per (object, tile) piece; every tile may hold a detected and an unseen piece.
    tile = cap.cone_tile_px > 0 ? cap.cone_tile_px : std::max(width, height);
    tiles_x = (width + tile - 1) / tile;
    tiles_y = (height + tile - 1) / tile;
    const std::size_t max_cones =
        std::max(max_entries, 2 * static_cast<std::size_t>(tiles_x) * tiles_y +
                                  static_cast<std::size_t>(cap.max_objects) + kMaxOutsidePieces);
    entries.resize(std::max(max_entries, max_cones));
    hull_vertices.resize(max_cones * vcap);
    vertex_store.resize(max_cones * vcap);
    plane_store.resize(max_cones * pcap);
    band_lo.assign(static_cast<std::size_t>(tiles_x) * tile, 0);
    band_hi.assign(static_cast<std::size_t>(tiles_x) * tile, -1);
    band_range.assign(static_cast<std::size_t>(tiles_x), 0.0f);
    band_used.assign(static_cast<std::size_t>(tiles_x), 0);
    piece_points.resize(2 * static_cast<std::size_t>(tile) + 2);
    piece_hull.resize(piece_points.size() + 1);
    for (std::size_t i = 0; i < max_cones; ++i) {
      hulls.push_back(std::make_unique<geo::SpanPolytope>(
          std::span<geo::Vec3>(vertex_store).subspan(i * vcap, vcap),
          std::span<geo::Plane>(plane_store).subspan(i * pcap, pcap)));
    }
    // Static unseen pieces: outside the view volume, and a depth camera's blind layer.
    if (depth) blind_layer.emplace(cam, volume, BlindLayerParams{});
    const std::size_t max_static =
        kMaxOutsidePieces + static_cast<std::size_t>(depth ? BlindLayerParams{}.max_pieces : 0);
    hull_ptrs.assign(max_cones + max_static, nullptr);
    kinds.assign(max_cones + max_static, wire::ObjectKind::kDetected);
    if (depth) {
      depth_learner.emplace(width, height, DepthLearnParams{});
    } else {
      colour_learner.emplace(width, height, ColourLearnParams{});
    }
    if (!guards.empty()) {
      // The largest piece: a cone, or a static one (UnseenPiece: 12 planes, BlindPiece: 18). A
      // larger one would overflow its clips: flagged, and bounded by its box (sound).
      guarded = std::make_unique<GuardedDistance>(volume, guards, std::max(pcap, std::size_t{18}));
      guard_kinds.assign(kinds.size(), wire::ObjectKind::kDetected);
      guard_order.assign(kinds.size(), {0.0, 0});
    }
  }

  void require_learned() const {
    if (!(depth ? depth_segmenter.has_value() : colour_segmenter.has_value())) {
      throw std::logic_error("CameraPipeline: process() before finish_learning()");
    }
  }

  ImageView<const float> range_view(const DepthFrame* df) const {
    if (df == nullptr) return {};
    return {width, height, df->range_m};
  }
  // A.d: the frame's amplitude when it has one per pixel (else none: the fixed sigma, as B.a),
  // and the margin of the cone starts (cone_hull.hpp).
  ImageView<const float> amplitude_view(const DepthFrame* df) const {
    if (df == nullptr || df->amplitude.size() != pixel_count) return {};
    return {width, height, df->amplitude};
  }
  SurfaceMargin surface_margin() const { return {.min_m = settings.surface_margin_m}; }

  // Records the components of one labelling as objects of `kind`.
  void collect(const LabellingResult& lr, wire::ObjectKind kind, const DepthFrame* df,
               std::size_t& n, bool& overflow) {
    // Unseen regions and colour objects have no range: their cones are whole cones.
    const ImageView<const float> range =
        kind == wire::ObjectKind::kUnseen ? ImageView<const float>{} : range_view(df);
    for (const Component& c : lr.components) {
      if (n >= records.size()) {
        overflow = true;  // cannot happen: capacities add up; counted if it ever does
        return;
      }
      ObjectRecord& rec = records[n++];
      rec.component = &c;
      rec.kind = kind;
      rec.summary =
          summarize(c, range, range.pixels.empty() ? ImageView<const float>{} : amplitude_view(df),
                    surface_margin());
      if (kind == wire::ObjectKind::kRobot) {
        rec.summary.min_start_m = robot_min_start(c, df);
        // Only the silhouette is used: a short pixel list is no loss here.
        rec.summary.flags = (c.overflow || c.silhouette_is_box) ? wire::object_flag::kMerged : 0;
      }
      if (rec.summary.flags != 0) overflow = true;
    }
  }

  // Where a robot part's shadow cone starts (depth): the minimum over its pixels of the rendered
  // robot range and, on the pixels B.a explained by a measurement, of that range or the measured
  // one, whichever is nearer, less the pixel's surface margin (cone_hull.hpp), as a detected
  // object's cone starts. B.a calls a pixel robot up to its tolerance (max(3 cm, 5 sigma): 10-20
  // cm for a grey object 3 m away) in front of the robot, so such an object lies in front of the
  // rendered surface; from the rendered surface alone the cone left it out of every piece of the
  // camera (a ball 25 cm in front of the arm: test_robot_fringe.cpp). A kRobot pixel that was
  // invalid measured nothing: the part's cone starts at the camera (0), so that a dark object in
  // front of the robot lies in the shadow, as robot_render.hpp's residual (d) says. On the demo's
  // PMDs about 100 of the robot's 5,000 pixels are such (mixed edge pixels), in most parts: the
  // shadows then reach back to the camera, which costs the fusion 5 % (test_fusion_sim.cpp);
  // separate cones for them cost four times as much. Colour: the whole cone.
  double robot_min_start(const Component& c, const DepthFrame* df) const {
    if (!depth || df == nullptr) return 0.0;
    const float* amplitude = amplitude_view(df).pixels.data();
    const SurfaceMargin margin = surface_margin();
    double m = std::numeric_limits<double>::infinity();
    for (const Run& run : c.runs) {
      const std::size_t base = static_cast<std::size_t>(run.y) * width;
      for (int x = run.x0; x <= run.x1; ++x) {
        const std::size_t i = base + static_cast<std::size_t>(x);
        const float rr = robot_range[i];
        if (classes[i] == kRobot && robot_unmeasured[i] != 0) return 0.0;
        if (classes[i] == kRobot) {
          const double mi =
              amplitude != nullptr ? static_cast<double>(margin.at(amplitude[i])) : margin.fixed();
          m = std::min(m, pixel_start_range(std::min(df->range_m[i], rr), mi));
        } else {
          m = std::min(m, static_cast<double>(rr));
        }
      }
    }
    return m;
  }

  // gateway: the completion path (complete()): level 5's steps without C.b, and B.a skipped
  // (not the frame) without a robot state. from_classes: `classes` already holds the frame's
  // segmentation (checked by the caller); A.a is skipped.
  const FrameResult& run(const DepthFrame* df, const BayerFrame* bf, const FrameMeta& meta,
                         const RobotJoints* robot, bool gateway = false, bool from_classes = false);
  // Appends the outside pieces after the first hull_count hulls; returns the total.
  std::size_t append_outside(std::size_t hull_count);
  void list_pixels(FrameResult& r, std::size_t n, const DepthFrame* df, bool& overflow);
  void lift_points(FrameResult& r, std::size_t n, bool& overflow, bool& degraded);
  std::size_t build_hulls(FrameResult& r, std::size_t n, const DepthFrame* df, bool& overflow,
                          bool& degraded);
  // One cone into slot `slot`; false when the pool is full.
  bool add_cone(std::size_t& slot, std::span<const geo::Pixel> silhouette, double start,
                const ObjectRecord& rec, std::uint8_t flags, std::size_t& vertices, bool& overflow,
                bool& degraded);
  void tiled_cones(const ObjectRecord& rec, const DepthFrame* df, std::size_t& slot,
                   std::size_t& vertices, bool& overflow, bool& degraded);
  void distance(FrameResult& r, std::size_t hull_count, const robot::RobotGeometry& g);
  // C.b over the first n pieces of hull_ptrs, outside the guarded volumes; degraded is set when
  // a guard's clip overflowed or failed.
  ZoneDistance occupied_distance(std::size_t n, bool detected_only, bool& degraded);
  std::unique_ptr<GuardedDistance> guarded;   // null without guarded volumes
  std::vector<wire::ObjectKind> guard_kinds;  // occupied_distance: kinds, guarded pieces masked
  std::vector<std::pair<double, std::size_t>> guard_order;  // and those pieces by lower bound

  static constexpr std::size_t kMaxOutsidePieces = kMaxUnseenPieces;

  cam::CameraModel camera;
  robot::KinematicModel robot_model;
  geo::Aabb monitored;
  PipelineCapacity capacity;
  PipelineSettings settings;
  bool depth;
  int width;
  int height;
  std::size_t pixel_count;

  std::optional<DepthBackgroundLearner> depth_learner;
  std::optional<ColourBackgroundLearner> colour_learner;
  std::optional<DepthSegmenter> depth_segmenter;
  std::optional<ColourSegmenter> colour_segmenter;

  std::vector<std::uint8_t> classes;
  std::vector<float> robot_range;
  std::vector<std::uint8_t> robot_mask;  // 1 where the rendered robot is (virtual detection)
  // Depth: 1 where a pixel was invalid before B.a made it kRobot (robot_min_start()).
  std::vector<std::uint8_t> robot_unmeasured;
  bool whole_robot_cones = false;           // complete_virtual()
  std::vector<std::uint8_t> unseen_pixels;  // A.b input of the unseen regions (unseen_mask)
  Labeller detected;
  Labeller unseen;
  Labeller robot_parts;
  LabellingResult no_components;  // an empty labelling (ok, nothing found)
  RayTable rays;
  ConeHullBuilder cones;
  RobotRenderer renderer;
  UnseenSpace outside;
  // Depth: the blind layer behind the foreground thresholds (blind_layer.hpp), static unseen
  // pieces recomputed whenever the thresholds change; empty before finish_learning() (camera)
  // or adopt_thresholds() (gateway). blind_state says whose thresholds built it.
  std::optional<BlindLayer> blind_layer;
  enum class BlindState : std::uint8_t { kNone, kOwn, kAdopted } blind_state = BlindState::kNone;
  std::uint8_t thresholds_generation = 0;  // of the own thresholds: 1..255, 0 before learning
  // The own segmenter's thresholds changed (learning, a new margin): new blind layer, next
  // generation (PROTOCOL.md 5.9). No heap.
  void own_thresholds_changed() {
    rebuild_own_blind_layer();
    thresholds_generation = thresholds_generation == 255 ? 1 : thresholds_generation + 1;
  }
  void rebuild_own_blind_layer() {
    blind_layer->update(depth_segmenter->foreground_threshold());
    blind_state = BlindState::kOwn;
  }
  // Set when a static unseen piece found no slot (hull_ptrs is sized so that this cannot happen):
  // the frame is then degraded and its distance 0, never a piece silently left out.
  bool static_truncated = false;
  std::size_t static_pieces() const {
    return outside.pieces().size() + (blind_layer ? blind_layer->pieces().size() : 0);
  }
  robot::LinkPoses link_poses;
  robot::RobotGeometry geometry;
  SafetyZone zone;

  std::vector<ObjectRecord> records;
  std::vector<wire::ObjectEntry> entries;
  std::vector<wire::PixelSample> samples;
  std::vector<float> sample_amplitude;  // levels 2, 3: amplitude of each sample (FrameResult)
  std::vector<wire::Point3f> points;
  std::vector<wire::Point3f> hull_vertices;
  std::vector<geo::Vec3> vertex_store;
  std::vector<geo::Plane> plane_store;
  std::vector<std::unique_ptr<geo::SpanPolytope>> hulls;
  std::vector<const geo::Polytope*> hull_ptrs;
  std::vector<wire::ObjectKind> kinds;
  // A.d tiling (build_hulls): tile size, counts, and the scratch of one band of tile rows.
  int tile = 16;
  int tiles_x = 1;
  int tiles_y = 1;
  std::vector<int> band_lo, band_hi;  // per tile column and row within the band: extremes
  std::vector<double> band_range;     // per tile column: the piece's min pixel_start_range()
  std::vector<std::uint8_t> band_used;
  std::vector<geo::Pixel> piece_points;
  std::vector<geo::Pixel> piece_hull;

  FrameResult result;
  Occupancy occupancy;
  PipelineCounters counters;
};

std::size_t CameraPipeline::Impl::append_outside(std::size_t hull_count) {
  std::size_t n = hull_count;
  static_truncated = false;
  auto append = [&](std::span<const geo::Polytope* const> pieces) {
    for (const geo::Polytope* piece : pieces) {
      if (n >= hull_ptrs.size()) {
        static_truncated = true;
        return;
      }
      hull_ptrs[n] = piece;
      kinds[n] = wire::ObjectKind::kUnseen;
      ++n;
    }
  };
  append(outside.pieces());
  // Principle 1: what the segmentation cannot see counts as occupied.
  if (blind_layer) append(blind_layer->pieces());
  return n;
}

void CameraPipeline::Impl::list_pixels(FrameResult& r, std::size_t n, const DepthFrame* df,
                                       bool& overflow) {
  std::size_t used = 0;
  const auto per_object = static_cast<std::size_t>(capacity.max_pixels_per_object);
  for (std::size_t i = 0; i < n; ++i) {
    const ObjectRecord& rec = records[i];
    const ImageView<const float> range =
        rec.kind == wire::ObjectKind::kDetected ? range_view(df) : ImageView<const float>{};
    const std::size_t room = std::min(per_object, samples.size() - used);
    const PixelListResult pl =
        object_pixel_samples(*rec.component, rec.summary, range,
                             std::span<wire::PixelSample>(samples).subspan(used, room));
    wire::ObjectEntry& e = entries[i];
    e.kind = rec.kind;
    e.count = static_cast<std::uint32_t>(pl.count);
    e.flags = rec.summary.flags;
    if (pl.reduced) {
      e.flags |= wire::object_flag::kMerged;
      overflow = true;
    }
    used += pl.count;
  }
  r.objects = std::span<const wire::ObjectEntry>(entries.data(), n);
  r.pixels = std::span<const wire::PixelSample>(samples.data(), used);
  // Each listed pixel's amplitude, for the gateway's B.a (unseen regions: nothing measured, 0).
  if (df != nullptr && df->amplitude.size() == pixel_count) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool measured = entries[i].kind != wire::ObjectKind::kUnseen;
      for (std::uint32_t j = 0; j < entries[i].count; ++j, ++k) {
        const wire::PixelSample& p = samples[k];
        const float a =
            measured ? df->amplitude[static_cast<std::size_t>(p.y) * width + p.x] : 0.0f;
        sample_amplitude[k] = std::isfinite(a) && a >= 0.0f ? a : 0.0f;
      }
    }
    r.amplitude = std::span<const float>(sample_amplitude.data(), used);
  }
}

void CameraPipeline::Impl::lift_points(FrameResult& r, std::size_t n, bool& overflow,
                                       bool& degraded) {
  (void)overflow;
  std::size_t in = 0, out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t count = entries[i].count;
    const LiftStats st = lift_object(rays, entries[i].kind, r.pixels.subspan(in, count),
                                     std::span<wire::Point3f>(points).subspan(out, 2 * count));
    if (!st.ok) degraded = true;
    entries[i].count = static_cast<std::uint32_t>(2 * count);  // level 3 counts points
    in += count;
    out += 2 * count;
  }
  r.points = std::span<const wire::Point3f>(points.data(), out);
}

bool CameraPipeline::Impl::add_cone(std::size_t& slot, std::span<const geo::Pixel> silhouette,
                                    double start, const ObjectRecord& rec, std::uint8_t flags,
                                    std::size_t& vertices, bool& overflow, bool& degraded) {
  if (slot >= hulls.size()) {
    overflow = true;
    return false;
  }
  geo::Polytope& hull = *hulls[slot];
  const ConeResult cr = cones.build(silhouette, start, hull);
  if (cr.status == ConeStatus::kBoxSilhouette) {
    overflow = true;
    flags |= wire::object_flag::kMerged;
  }
  if (!cr.ok()) degraded = true;
  hull_ptrs[slot] = &hull;
  kinds[slot] = rec.kind;
  wire::ObjectEntry& e = entries[slot];
  e.kind = rec.kind;
  e.flags = flags;
  const std::size_t written =
      write_vertices(hull, std::span<wire::Point3f>(hull_vertices).subspan(vertices));
  e.count = static_cast<std::uint32_t>(written);
  vertices += written;
  ++slot;
  return true;
}

// The cones of one object, one per image tile it touches: the runs are cut at the tile
// borders, each piece's silhouette is the hull of its row extremes (hull2d), and a depth-detected
// piece starts at its own minimum of range - margin over its pixels (cone_hull.hpp: the margin
// follows each pixel's amplitude) and, at the tile's border, their foreground 8-neighbours in
// the next pieces (a flying pixel there may hold its neighbour's surface). Every pixel of the
// object is in exactly one piece, so the union of the pieces' cones covers what the object's
// single cone covers where it matters (the object's pixels), with less of the space between its
// parts. O(pixels of the object; 9 per tile-border pixel).
void CameraPipeline::Impl::tiled_cones(const ObjectRecord& rec, const DepthFrame* df,
                                       std::size_t& slot, std::size_t& vertices, bool& overflow,
                                       bool& degraded) {
  const Component& c = *rec.component;
  const bool measured = depth && rec.kind == wire::ObjectKind::kDetected && df != nullptr;
  const SurfaceMargin margin = surface_margin();
  const double fixed_margin = margin.fixed();
  const float* amplitude = measured ? amplitude_view(df).pixels.data() : nullptr;
  // A pixel's start: its range minus its margin (from its amplitude, else the fixed sigma's); an
  // unusable range gives 0: the piece's cone starts at the camera.
  const auto start_at = [&](std::size_t i) {
    return pixel_start_range(df->range_m[i], amplitude != nullptr
                                                 ? static_cast<double>(margin.at(amplitude[i]))
                                                 : fixed_margin);
  };
  // A pixel on its tile's border also takes the starts of its foreground 8-neighbours (pieces of
  // the same object across the border): a pixel straddling a depth edge (a flying pixel, its
  // range between the surfaces it mixes) may hold in its footprint the near surface its
  // neighbour measures. Inside the tile such a neighbour is in the same piece (8-connected).
  const auto border_start = [&](int x, int y) {
    double m = std::numeric_limits<double>::infinity();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int xn = x + dx, yn = y + dy;
        if ((dx == 0 && dy == 0) || xn < 0 || yn < 0 || xn >= width || yn >= height) continue;
        const std::size_t i = static_cast<std::size_t>(yn) * width + static_cast<std::size_t>(xn);
        if (classes[i] == kForeground) m = std::min(m, start_at(i));
      }
    }
    return m;
  };
  const std::size_t first_slot = slot;
  const std::size_t first_vertex = vertices;
  auto emit_band = [&](int band) -> bool {
    for (int tx = 0; tx < tiles_x; ++tx) {
      if (band_used[static_cast<std::size_t>(tx)] == 0) continue;
      band_used[static_cast<std::size_t>(tx)] = 0;
      std::size_t n = 0;
      for (int row = 0; row < tile; ++row) {
        const std::size_t i = static_cast<std::size_t>(tx) * tile + row;
        if (band_lo[i] > band_hi[i]) continue;
        piece_points[n++] = {band_lo[i], band * tile + row};
        piece_points[n++] = {band_hi[i], band * tile + row};
        band_lo[i] = 0;
        band_hi[i] = -1;
      }
      const std::size_t corners =
          geo::hull2d(std::span<geo::Pixel>(piece_points.data(), n), piece_hull);
      const double start = measured ? cone_start_of(band_range[static_cast<std::size_t>(tx)]) : 0.0;
      if (!add_cone(slot, std::span<const geo::Pixel>(piece_hull.data(), corners), start, rec,
                    rec.summary.flags, vertices, overflow, degraded)) {
        return false;
      }
    }
    return true;
  };
  const auto reset_band = [&]() {
    std::fill(band_lo.begin(), band_lo.end(), 0);
    std::fill(band_hi.begin(), band_hi.end(), -1);
    std::fill(band_used.begin(), band_used.end(), 0);
  };
  int band = -1;
  bool full = false;
  for (const Run& run : c.runs) {
    const int b = run.y / tile;
    if (b != band) {
      if (band >= 0 && !emit_band(band)) {
        full = true;
        break;
      }
      band = b;
    }
    const int row = run.y - band * tile;
    for (int tx = run.x0 / tile; tx <= run.x1 / tile; ++tx) {
      const int x0 = std::max<int>(run.x0, tx * tile);
      const int x1 = std::min<int>(run.x1, tx * tile + tile - 1);
      const std::size_t i = static_cast<std::size_t>(tx) * tile + row;
      auto& used = band_used[static_cast<std::size_t>(tx)];
      double& nearest = band_range[static_cast<std::size_t>(tx)];
      if (used == 0) {
        used = 1;
        nearest = std::numeric_limits<double>::infinity();
      }
      if (band_lo[i] > band_hi[i]) {
        band_lo[i] = x0;
        band_hi[i] = x1;
      } else {
        band_lo[i] = std::min(band_lo[i], x0);
        band_hi[i] = std::max(band_hi[i], x1);
      }
      if (measured) {
        const std::size_t base = static_cast<std::size_t>(run.y) * width;
        const bool border_row = row == 0 || row == tile - 1;
        for (int x = x0; x <= x1; ++x) {
          nearest = std::min(nearest, start_at(base + static_cast<std::size_t>(x)));
          if (border_row || x == tx * tile || x == tx * tile + tile - 1)
            nearest = std::min(nearest, border_start(x, run.y));
        }
      }
    }
  }
  if (!full && band >= 0 && !emit_band(band)) full = true;
  if (full) {
    // The pool is full: this object's pieces become its one whole cone (conservative), flagged.
    reset_band();
    slot = first_slot;
    vertices = first_vertex;
    const double start = measured ? cone_start_of(rec.summary.min_start_m) : 0.0;
    add_cone(slot, c.silhouette, start, rec,
             static_cast<std::uint8_t>(rec.summary.flags | wire::object_flag::kMerged), vertices,
             overflow, degraded);
    overflow = true;
  }
}

std::size_t CameraPipeline::Impl::build_hulls(FrameResult& r, std::size_t n, const DepthFrame* df,
                                              bool& overflow, bool& degraded) {
  std::size_t vertices = 0;
  std::size_t slot = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const ObjectRecord& rec = records[i];
    if (rec.kind == wire::ObjectKind::kRobot) {
      // The robot's virtual detection (its shadow cone): whole silhouette, from where anything
      // B.a called robot may be (robot_min_start()).
      add_cone(slot, rec.component->silhouette,
               whole_robot_cones ? 0.0 : cone_start_of(rec.summary.min_start_m), rec,
               rec.summary.flags, vertices, overflow, degraded);
      continue;
    }
    tiled_cones(rec, df, slot, vertices, overflow, degraded);
  }
  r.objects = std::span<const wire::ObjectEntry>(entries.data(), slot);
  r.hull_vertices = std::span<const wire::Point3f>(hull_vertices.data(), vertices);
  r.hulls = std::span<const geo::Polytope* const>(hull_ptrs.data(), slot);
  return slot;
}

void CameraPipeline::Impl::distance(FrameResult& r, std::size_t hull_count,
                                    const robot::RobotGeometry& g) {
  wire::MinimumDistance& d = r.distance;
  d.frame = r.info;
  // The space outside this camera's view volume counts as occupied (unseen).
  const std::size_t n = append_outside(hull_count);
  if (static_truncated || !build_safety_zone(g, settings.safety_margin_m, zone)) {
    d.distance = 0.0f;
    r.info.flags |= wire::frame_flag::kDegraded;
    d.frame = r.info;
    return;
  }
  bool guard_degraded = false;
  const ZoneDistance zd = occupied_distance(n, false, guard_degraded);
  if (guard_degraded) {
    r.info.flags |= wire::frame_flag::kDegraded;
    d.frame = r.info;
  }
  if (!zd.valid) {
    d.distance = 0.0f;
    r.info.flags |= wire::frame_flag::kDegraded;
    d.frame = r.info;
    return;
  }
  d.object_count = static_cast<std::uint16_t>(std::min(zd.objects, 0xFFFF));
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (zd.object < 0) {
    d.distance = kInf;
    d.detected_distance = kInf;
    d.flags |= wire::distance_flag::kNoObject | wire::distance_flag::kNoDetectedObject;
    return;
  }
  // Rounded down to float: never reports more than the computed distance (monotone, so the
  // detected distance stays >= the overall one).
  auto down = [](double v) {
    float f = static_cast<float>(v);
    if (static_cast<double>(f) > v) f = std::nextafter(f, 0.0f);
    return std::max(f, 0.0f);
  };
  auto point = [](const geo::Vec3& p) {
    return wire::Point3f{static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z())};
  };
  d.distance = down(zd.distance);
  d.robot_point = point(zd.robot_point);
  d.object_point = point(zd.object_point);
  d.detected_distance = d.distance;
  d.detected_point = d.object_point;
  if (!zd.unseen) return;
  d.flags |= wire::distance_flag::kUnseenSpaceClosest;
  // Unseen space is closest: the closest detected object too, for the gateway's plausibility
  // check (a camera's unseen space is no evidence of an object in another camera's shadow).
  const ZoneDistance zdet = occupied_distance(n, true, guard_degraded);
  if (guard_degraded) {
    r.info.flags |= wire::frame_flag::kDegraded;
    d.frame = r.info;
  }
  if (!zdet.valid) return;  // keep the unseen point as the evidence (as before this field)
  if (zdet.object < 0) {
    d.detected_distance = kInf;
    d.detected_point = {};
    d.flags |= wire::distance_flag::kNoDetectedObject;
    return;
  }
  d.detected_distance = std::max(down(zdet.distance), d.distance);
  d.detected_point = point(zdet.object_point);
}

ZoneDistance CameraPipeline::Impl::occupied_distance(std::size_t n, bool detected_only,
                                                     bool& degraded) {
  const auto all = std::span<const geo::Polytope* const>(hull_ptrs.data(), n);
  const auto ks = std::span<const wire::ObjectKind>(kinds.data(), n);
  const ZoneDistance plain = minimum_distance(zone, all, ks, detected_only);
  if (!guarded || !plain.valid || plain.object < 0) return plain;
  // A guard only raises the distance of a piece that meets it: when the closest piece meets
  // none, it stays the closest.
  if (!guarded->meets(all[static_cast<std::size_t>(plain.object)]->bounds())) return plain;
  // Else the pieces that meet no guard at once (the others masked as kRobot, which the query
  // skips), then those that do one by one, clipped only while closer than the best so far.
  const auto masked = std::span<wire::ObjectKind>(guard_kinds.data(), n);
  for (std::size_t i = 0; i < n; ++i)
    masked[i] = guarded->meets(all[i]->bounds()) ? wire::ObjectKind::kRobot : ks[i];
  ZoneDistance best = minimum_distance(zone, all, masked, detected_only);
  if (!best.valid) return plain;  // cannot happen after the call above: keep the plain one
  // Nearest first by a box bound: once that bound reaches the best, no later piece can beat it.
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (masked[i] != wire::ObjectKind::kRobot || ks[i] == wire::ObjectKind::kRobot) continue;
    if (all[i]->empty()) continue;
    guard_order[m++] = {zone_lower_bound(zone, all[i]->bounds()), i};
  }
  std::sort(guard_order.begin(), guard_order.begin() + static_cast<std::ptrdiff_t>(m));
  for (std::size_t j = 0; j < m; ++j) {
    if (guard_order[j].first >= best.distance) break;
    const std::size_t i = guard_order[j].second;
    ZoneDistance whole = minimum_distance(zone, all.subspan(i, 1), ks.subspan(i, 1), detected_only);
    if (!whole.valid) return plain;
    if (whole.object < 0 || whole.distance >= best.distance) continue;
    whole.object = static_cast<int>(i);
    const GuardedDistance::Result& g = guarded->distance(zone, *all[i], whole);
    degraded = degraded || g.degraded;
    if (g.outcome == GuardedDistance::Outcome::kInside) continue;
    const ZoneDistance& z = g.outcome == GuardedDistance::Outcome::kClipped ? g.zd : whole;
    if (z.distance < best.distance) best = z;
  }
  best.objects = plain.objects;
  return best;
}

const FrameResult& CameraPipeline::Impl::run(const DepthFrame* df, const BayerFrame* bf,
                                             const FrameMeta& meta, const RobotJoints* robot,
                                             bool gateway, bool from_classes) {
  if (!from_classes) require_learned();
  FrameResult& r = result;
  r = FrameResult{};
  occupancy = Occupancy{};
  const int level = gateway ? 5 : settings.level;
  r.level = level;
  r.info.frame_number = meta.frame_number;
  r.info.camera = depth ? wire::CameraKind::kDepth : wire::CameraKind::kColour;
  // The thresholds this frame is segmented with (PROTOCOL.md 5.1); the gateway's own runs name
  // none.
  r.info.thresholds = depth && !gateway ? thresholds_generation : 0;
  if (meta.unsynchronised) r.info.flags |= wire::frame_flag::kNotSynchronised;
  ++counters.frames;
  const ImageView<std::uint8_t> cls(width, height, classes);
  StageTimer timer(r);

  // A.a. A corrupt frame carries no measurement: every ray is unseen.
  bool shape_ok = true;
  bool degraded = false;
  if (meta.corrupt) {
    ++counters.corrupt_frames;
    std::fill(classes.begin(), classes.end(), kInvalid);
    degraded = true;
  } else if (from_classes) {
    // The caller wrote the segmentation into `classes`.
  } else if (level >= 1) {
    const SegmentStats st =
        depth ? depth_segmenter->segment(*df, cls) : colour_segmenter->segment(*bf, cls);
    shape_ok = st.ok;
    if (!depth && st.gain_clamped) degraded = true;
  } else {
    shape_ok = depth
                   ? (df->width == width && df->height == height &&
                      df->range_m.size() == pixel_count && df->valid.size() == pixel_count)
                   : (bf->width == width && bf->height == height && bf->raw.size() == pixel_count);
  }
  if (!shape_ok) {
    ++counters.rejected_frames;
    return r;
  }
  r.ok = true;
  timer.lap(Stage::kSegment);
  // Hulls in the occupancy (with the outside pieces after the first hull_count); none: npos.
  std::size_t occupancy_n = static_cast<std::size_t>(-1);
  std::size_t hull_count = 0;
  auto finish = [&](bool overflow) -> const FrameResult& {
    // Blind-layer pieces merged into bigger ones (a superset): visible on every occupancy.
    if (occupancy_n != static_cast<std::size_t>(-1) && blind_layer && blind_layer->overflow())
      overflow = true;
    if (occupancy_n != static_cast<std::size_t>(-1) && static_truncated)
      r.info.flags |= wire::frame_flag::kDegraded;
    if (overflow) {
      r.info.flags |= wire::frame_flag::kCapacityOverflow;
      ++counters.overflow_frames;
    }
    if (degraded) r.info.flags |= wire::frame_flag::kDegraded;
    if (r.level == 5) r.distance.frame = r.info;
    if (occupancy_n != static_cast<std::size_t>(-1)) {
      occupancy.ok = true;
      occupancy.info = r.info;
      occupancy.hulls = std::span<const geo::Polytope* const>(hull_ptrs.data(), occupancy_n);
      occupancy.kinds = std::span<const wire::ObjectKind>(kinds.data(), occupancy_n);
      occupancy.outside_first = hull_count;
    }
    return r;
  };
  if (level == 0) return finish(false);
  r.classes = cls;
  if (level == 1) return finish(false);

  // B.a (levels 4, 5; lower levels leave it to the gateway, paper III.C): the robot at the
  // robot state's configuration, rendered into this camera, explains its own pixels. At level 4
  // it only keeps the robot's pixels out of the objects' hulls (where an object touches the
  // robot in the image, one hull of both would pass through the robot and be unknown as a
  // whole); the gateway still checks every hull against its own rendering. Without a fresh
  // robot state level 4 goes on as before: the robot's pixels stay in the objects.
  bool robot_known = false;
  if (level >= 4) {
    const bool fresh = robot != nullptr && robot->dof == robot_model.dof &&
                       robot->measured_ns <= meta.capture_ns + settings.max_robot_state_age_ns &&
                       meta.capture_ns <= robot->measured_ns + settings.max_robot_state_age_ns;
    if (fresh) {
      r.info.robot_state_sequence = robot->sequence;
      const std::span<const double> q(robot->q.data(), static_cast<std::size_t>(robot->dof));
      robot_known = robot::forward_kinematics(robot_model, q, link_poses) &&
                    robot::world_geometry(robot_model, link_poses, geometry);
    }
    if (!robot_known && level == 5) {
      // Nowhere known for the robot: nothing is known to be safe.
      ++counters.stale_robot_frames;
      r.info.flags |= wire::frame_flag::kRobotStateStale;
      if (gateway) r.info.robot_state_sequence = wire::kNoRobotState;
      r.distance.distance = 0.0f;
      timer.lap(Stage::kVirtualRobot);
      // The gateway goes on without B.a: the robot's pixels stay unknown objects (safe side).
      if (!gateway) return finish(false);
    }
  }
  if (robot_known) {
    const ImageView<float> rr(width, height, robot_range);
    const RobotRenderStats rs = renderer.render(geometry, 0.0f, rr);
    if (!rs.ok) degraded = true;
    // The classification also writes the robot mask (1 where the robot is rendered).
    const ImageView<std::uint8_t> mask(width, height, robot_mask);
    if (depth) {  // before B.a relabels them (robot_min_start())
      for (std::size_t i = 0; i < pixel_count; ++i)
        robot_unmeasured[i] = classes[i] == kInvalid ? 1 : 0;
    }
    const RobotClassifyStats cs =
        depth ? classify_robot_depth(cls, range_view(df),
                                     df->amplitude.size() == pixel_count
                                         ? ImageView<const float>(width, height, df->amplitude)
                                         : ImageView<const float>{},
                                     rr, {}, mask)
              : classify_robot_colour(cls, rr, mask);
    if (!cs.ok) {  // refused: nothing written
      degraded = true;
      for (std::size_t i = 0; i < pixel_count; ++i) {
        robot_mask[i] = std::isfinite(robot_range[i]) ? 1 : 0;
      }
    }
    timer.lap(Stage::kVirtualRobot);
  }

  // A.b: detected objects, and unseen regions (invalid rays; a corrupt frame: all of it).
  LabellingParams fg;
  fg.min_pixels = settings.min_object_pixels;
  fg.foreground = kForeground;
  const LabellingResult& objects = detected.label(cls, fg);
  // Unseen: the invalid rays grown by one pixel (their neighbours' returns are mixtures).
  const ImageView<std::uint8_t> blind_mask(width, height, unseen_pixels);
  const std::uint32_t unseen_count = unseen_mask(cls, blind_mask);
  LabellingParams inv;
  inv.min_pixels = 1;  // unseen space is never noise
  inv.foreground = kForeground;
  // Nothing unseen (the usual colour frame): an empty labelling, without the pass.
  const LabellingResult& blind = unseen_count > 0 ? unseen.label(blind_mask, inv) : no_components;
  bool overflow = objects.object_overflow || blind.object_overflow;
  std::size_t n = 0;
  collect(objects, wire::ObjectKind::kDetected, df, n, overflow);
  collect(blind, wire::ObjectKind::kUnseen, df, n, overflow);
  if (robot_known) {
    LabellingParams rp;
    rp.min_pixels = 1;
    rp.foreground = 1;
    const LabellingResult& parts =
        robot_parts.label(ImageView<const std::uint8_t>(width, height, robot_mask), rp);
    collect(parts, wire::ObjectKind::kRobot, df, n, overflow);
  }
  timer.lap(Stage::kLabel);

  if (level == 2 || level == 3) {
    list_pixels(r, n, df, overflow);
    if (level == 2) return finish(overflow);
    lift_points(r, n, overflow, degraded);
    timer.lap(Stage::kLift);
    return finish(overflow);
  }

  // A.d (levels 4, 5).
  hull_count = build_hulls(r, n, df, overflow, degraded);
  timer.lap(Stage::kHull);
  if (level == 4 || gateway) {
    occupancy_n = append_outside(hull_count);
    return finish(overflow);
  }

  // C.a / C.b.
  distance(r, hull_count, geometry);
  occupancy_n = std::min(hull_count + static_pieces(), hull_ptrs.size());
  timer.lap(Stage::kDistance);
  return finish(overflow);
}

CameraPipeline::CameraPipeline(const cam::CameraModel& camera, const robot::KinematicModel& robot,
                               const geo::Aabb& monitored_volume, const PipelineCapacity& capacity,
                               const PipelineSettings& settings,
                               std::span<const geo::Aabb> guarded_volumes) {
  const auto& in = camera.intrinsics;
  if (in.width <= 0 || in.height <= 0 || in.width > 65535 || in.height > 65535 || !(in.fx > 0) ||
      !(in.fy > 0)) {
    throw std::invalid_argument("CameraPipeline: invalid camera intrinsics");
  }
  if (monitored_volume.empty())
    throw std::invalid_argument("CameraPipeline: empty monitored volume");
  if (capacity.max_objects < 1 || capacity.max_unseen_objects < 1 ||
      capacity.max_pixels_per_object < 1 || capacity.max_hull_vertices < 4) {
    throw std::invalid_argument(
        "CameraPipeline: capacities need max_objects, max_unseen_objects, max_pixels_per_object "
        ">= 1 and max_hull_vertices >= 4");
  }
  if (!valid_settings(settings)) throw std::invalid_argument("CameraPipeline: invalid settings");
  impl_ =
      std::make_unique<Impl>(camera, robot, monitored_volume, capacity, settings, guarded_volumes);
}

CameraPipeline::~CameraPipeline() = default;

int CameraPipeline::learning_frames() const {
  return impl_->depth ? DepthLearnParams{}.frames : ColourLearnParams{}.frames;
}

void CameraPipeline::learn(const DepthFrame& frame) {
  if (!impl_->depth_learner) throw std::invalid_argument("CameraPipeline: not learning depth");
  impl_->depth_learner->add(frame);
}

void CameraPipeline::learn(const BayerFrame& frame) {
  if (!impl_->colour_learner) throw std::invalid_argument("CameraPipeline: not learning colour");
  impl_->colour_learner->add(frame);
}

bool CameraPipeline::learning_done() const {
  return impl_->depth ? (impl_->depth_learner && impl_->depth_learner->full())
                      : (impl_->colour_learner && impl_->colour_learner->full());
}

void CameraPipeline::finish_learning() {
  Impl& m = *impl_;
  if (m.depth) {
    if (!m.depth_learner) throw std::logic_error("CameraPipeline: background already learned");
    DepthSegmentParams p;
    p.k_sigma = m.settings.depth_k_sigma;
    p.min_margin_m = m.settings.depth_min_margin_m;
    DepthBackgroundModel model = m.depth_learner->finish();
    // The amplitude cue when the camera delivers amplitude (a recording may not have it).
    p.use_amplitude = !model.amplitude.empty();
    m.depth_segmenter.emplace(model, p);
    m.depth_learner.reset();
    m.own_thresholds_changed();
  } else {
    if (!m.colour_learner) throw std::logic_error("CameraPipeline: background already learned");
    ColourSegmentParams p;
    p.min_margin_dn = m.settings.colour_min_margin_dn;
    m.colour_segmenter.emplace(m.colour_learner->finish(), p);
    m.colour_learner.reset();
  }
}

bool CameraPipeline::configure(const PipelineSettings& settings) {
  Impl& m = *impl_;
  if (!valid_settings(settings)) return false;
  const bool new_margin = settings.depth_k_sigma != m.settings.depth_k_sigma ||
                          settings.depth_min_margin_m != m.settings.depth_min_margin_m;
  if (m.depth_segmenter &&
      !m.depth_segmenter->set_range_margin(settings.depth_k_sigma, settings.depth_min_margin_m)) {
    return false;
  }
  if (m.colour_segmenter && !m.colour_segmenter->set_threshold(m.colour_segmenter->params().k_sigma,
                                                               settings.colour_min_margin_dn)) {
    return false;
  }
  m.settings = settings;
  // New range margin: new thresholds, new blind layer, a new generation (no heap).
  if (m.depth_segmenter && new_margin) m.own_thresholds_changed();
  return true;
}

std::span<const float> CameraPipeline::foreground_thresholds() const {
  return impl_->depth_segmenter ? impl_->depth_segmenter->foreground_threshold()
                                : std::span<const float>{};
}

std::uint8_t CameraPipeline::thresholds_generation() const {
  return impl_->thresholds_generation;
}

bool CameraPipeline::adopt_thresholds(std::span<const float> threshold) {
  Impl& m = *impl_;
  if (!m.depth || threshold.size() != m.pixel_count) return false;
  m.blind_layer->update(threshold);
  m.blind_state = Impl::BlindState::kAdopted;
  return true;
}

void CameraPipeline::forget_thresholds() {
  Impl& m = *impl_;
  if (m.blind_state != Impl::BlindState::kAdopted) return;
  m.blind_layer->clear();
  m.blind_state = Impl::BlindState::kNone;
}

bool CameraPipeline::has_adopted_thresholds() const {
  return impl_->blind_state == Impl::BlindState::kAdopted;
}

const PipelineSettings& CameraPipeline::settings() const {
  return impl_->settings;
}

const FrameResult& CameraPipeline::process(const DepthFrame& frame, const FrameMeta& meta,
                                           const RobotJoints* robot) {
  if (!impl_->depth) throw std::invalid_argument("CameraPipeline: depth frame for a colour camera");
  return impl_->run(&frame, nullptr, meta, robot);
}

const FrameResult& CameraPipeline::process(const BayerFrame& frame, const FrameMeta& meta,
                                           const RobotJoints* robot) {
  if (impl_->depth) throw std::invalid_argument("CameraPipeline: colour frame for a depth camera");
  return impl_->run(nullptr, &frame, meta, robot);
}

const FrameResult& CameraPipeline::complete(ImageView<const std::uint8_t> classes,
                                            ImageView<const float> range, const FrameMeta& meta,
                                            const RobotJoints* robot) {
  return complete(classes, range, ImageView<const float>{}, meta, robot);
}

const FrameResult& CameraPipeline::complete(ImageView<const std::uint8_t> classes,
                                            ImageView<const float> range,
                                            ImageView<const float> amplitude, const FrameMeta& meta,
                                            const RobotJoints* robot) {
  Impl& m = *impl_;
  const bool no_amplitude = amplitude.pixels.empty() && amplitude.width == 0;
  const bool shape_ok = classes.same_shape(m.width, m.height) &&
                        (m.depth ? range.same_shape(m.width, m.height)
                                 : (range.pixels.empty() && range.width == 0)) &&
                        (no_amplitude || (m.depth && amplitude.same_shape(m.width, m.height)));
  if (!shape_ok) {
    FrameResult& r = m.result;
    r = FrameResult{};
    m.occupancy = Occupancy{};
    r.level = 5;
    r.info.frame_number = meta.frame_number;
    r.info.camera = m.depth ? wire::CameraKind::kDepth : wire::CameraKind::kColour;
    ++m.counters.frames;
    ++m.counters.rejected_frames;
    return r;
  }
  // Only background and foreground are taken as given; anything else is unseen.
  for (std::size_t i = 0; i < m.pixel_count; ++i) {
    const std::uint8_t c = classes.pixels[i];
    m.classes[i] = (c == kBackground || c == kForeground) ? c : kInvalid;
  }
  if (!m.depth) return m.run(nullptr, nullptr, meta, robot, true, true);
  const DepthFrame view{m.width, m.height, range.pixels, {}, amplitude.pixels};
  return m.run(&view, nullptr, meta, robot, true, true);
}

const FrameResult& CameraPipeline::complete_virtual(ImageView<const std::uint8_t> empty,
                                                    ImageView<const float> range,
                                                    const FrameMeta& meta,
                                                    const RobotJoints* robot) {
  struct Whole {
    bool& flag;
    explicit Whole(bool& f) : flag(f) { flag = true; }
    ~Whole() { flag = false; }
    Whole(const Whole&) = delete;
    Whole& operator=(const Whole&) = delete;
  } whole(impl_->whole_robot_cones);
  return complete(empty, range, meta, robot);
}

const FrameResult& CameraPipeline::complete(const DepthFrame& frame, const FrameMeta& meta,
                                            const RobotJoints* robot) {
  Impl& m = *impl_;
  if (!m.depth) throw std::invalid_argument("CameraPipeline: depth frame for a colour camera");
  m.require_learned();
  // Segmented here with the own thresholds: the blind layer must be theirs (once per switch).
  if (m.blind_state != Impl::BlindState::kOwn) m.rebuild_own_blind_layer();
  return m.run(&frame, nullptr, meta, robot, true);
}

const FrameResult& CameraPipeline::complete(const BayerFrame& frame, const FrameMeta& meta,
                                            const RobotJoints* robot) {
  if (impl_->depth) throw std::invalid_argument("CameraPipeline: colour frame for a depth camera");
  return impl_->run(nullptr, &frame, meta, robot, true);
}

const Occupancy& CameraPipeline::occupancy() const {
  return impl_->occupancy;
}

bool CameraPipeline::background_learned() const {
  return impl_->depth ? impl_->depth_segmenter.has_value() : impl_->colour_segmenter.has_value();
}

const cam::CameraModel& CameraPipeline::camera() const {
  return impl_->camera;
}

const PipelineCounters& CameraPipeline::counters() const {
  return impl_->counters;
}

}  // namespace vigil::pipeline
