#include "gateway/completion/camera_completer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shared/geometry/hull2d.hpp"
#include "shared/pipeline/blind_layer.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/unseen_space.hpp"
#include "shared/wire/payload_image.hpp"
#include "shared/wire/payload_objects.hpp"
#include "shared/wire/payload_status.hpp"
#include "shared/wire/payload_thresholds.hpp"

namespace vigil::completion {

namespace {

using pipeline::kBackground;
using pipeline::kForeground;
using pipeline::kInvalid;

fusion::PieceKind piece_kind(wire::ObjectKind k) {
  switch (k) {
    case wire::ObjectKind::kUnseen:
      return fusion::PieceKind::kUnseen;
    case wire::ObjectKind::kRobot:
      return fusion::PieceKind::kRobotShadow;
    case wire::ObjectKind::kDetected:
      break;
  }
  return fusion::PieceKind::kUnknown;
}

// The amplitude of a rebuilt foreground pixel the camera did not list (levels 2, 3: a reduced
// object's filled silhouette): classify_robot_depth's tolerance at an amplitude >= 1 is exactly
// its fixed-sigma fallback, the narrowest it has (amplitude 0 would be the widest, 1 m: a pixel
// that far in front of the robot would count as robot). The conservative reading.
constexpr float kNoAmplitude = 1.0f;

CompletionError from_wire(wire::Error e) {
  return e == wire::Error::kCapacity ? CompletionError::kCapacity : CompletionError::kMalformed;
}

// Hull slots the pipeline can produce (camera_pipeline.cpp sizes its pool the same way; more
// than this at run time gives the safe state, never a loss).
std::size_t pipeline_hull_capacity(const pipeline::PipelineCapacity& c, int width, int height) {
  const int tile = c.cone_tile_px > 0 ? c.cone_tile_px : std::max(width, height);
  const std::size_t tiles = static_cast<std::size_t>((width + tile - 1) / tile) *
                            static_cast<std::size_t>((height + tile - 1) / tile);
  const std::size_t entries = 2 * static_cast<std::size_t>(c.max_objects) +
                              static_cast<std::size_t>(c.max_unseen_objects) +
                              pipeline::kMaxUnseenPieces;
  return std::max(entries, 2 * tiles + static_cast<std::size_t>(c.max_objects) +
                               pipeline::kMaxUnseenPieces) +
         pipeline::kMaxUnseenPieces;
}

}  // namespace

std::string_view to_string(CompletionError e) {
  switch (e) {
    case CompletionError::kOk:
      return "ok";
    case CompletionError::kMalformed:
      return "malformed payload";
    case CompletionError::kCapacity:
      return "counts beyond the completer's capacity";
    case CompletionError::kWrongCameraKind:
      return "payload of the other camera kind";
    case CompletionError::kShapeMismatch:
      return "image size or point layout does not match the camera";
    case CompletionError::kUnsupportedType:
      return "not a level payload";
    case CompletionError::kNotLearned:
      return "level 0 before the background was learned";
    case CompletionError::kNoRobotState:
      return "no usable robot state: the robot's shadow is unknown";
    case CompletionError::kPoolOverflow:
      return "more pieces than the pool holds";
    case CompletionError::kNoThresholds:
      return "depth frame without the foreground thresholds it was segmented with";
    case CompletionError::kNotSynchronised:
      return "captured before the camera had a time reference: its age is unknown";
  }
  return "?";
}

CameraCompleter::CameraCompleter(std::uint16_t camera_id, const cam::CameraModel& camera,
                                 const robot::KinematicModel& robot,
                                 const geo::Aabb& monitored_volume,
                                 const CompleterCapacity& capacity,
                                 const CompleterSettings& settings)
    : camera_id_(camera_id),
      camera_(camera),
      volume_(monitored_volume),
      capacity_(capacity),
      settings_(settings),
      depth_(camera.type == cam::SensorType::kPmd),
      width_(camera.intrinsics.width),
      height_(camera.intrinsics.height),
      pixel_count_(static_cast<std::size_t>(std::max(0, width_)) *
                   static_cast<std::size_t>(std::max(0, height_))),
      hull_scratch_(std::max<std::size_t>(capacity.max_hull_vertices, 4)) {
  if (!(settings.shadow_tolerance_m >= 0.0) || !std::isfinite(settings.shadow_tolerance_m)) {
    throw std::invalid_argument("CameraCompleter: shadow_tolerance_m must be finite and >= 0");
  }
  if (capacity.max_hull_vertices < 4 || capacity.max_objects > 65535) {
    throw std::invalid_argument(
        "CameraCompleter: max_objects must be 0..65535 and max_hull_vertices >= 4");
  }
  // The pipeline checks intrinsics, volume, capacities and settings (throws).
  pipe_ = std::make_unique<pipeline::CameraPipeline>(camera, robot, monitored_volume,
                                                     capacity.pipeline, settings.pipeline);
  if (depth_) rays_ = std::make_unique<pipeline::RayTable>(camera, monitored_volume);
  if (capacity_.max_objects == 0) {
    capacity_.max_objects = static_cast<std::uint32_t>(
        std::min<std::size_t>(65535, pipeline_hull_capacity(capacity_.pipeline, width_, height_)));
  }
  if (capacity_.max_pixels == 0)
    capacity_.max_pixels = static_cast<std::uint32_t>(2 * pixel_count_);
  if (capacity_.max_pixels_per_object == 0)
    capacity_.max_pixels_per_object = static_cast<std::uint32_t>(pixel_count_);

  const auto w16 = static_cast<std::uint16_t>(width_);
  const auto h16 = static_cast<std::uint16_t>(height_);
  image_limits_.max_width = w16;
  image_limits_.max_height = h16;
  pixel_limits_ = image_limits_;
  pixel_limits_.max_objects = capacity_.max_objects;
  pixel_limits_.max_points_per_object = capacity_.max_pixels_per_object;
  pixel_limits_.max_total_points = capacity_.max_pixels;
  point_limits_ = pixel_limits_;
  point_limits_.max_points_per_object = 2 * capacity_.max_pixels_per_object;
  point_limits_.max_total_points = 2 * capacity_.max_pixels;
  hull_limits_ = pixel_limits_;
  hull_limits_.max_points_per_object = capacity_.max_hull_vertices;
  hull_limits_.max_total_points = capacity_.max_objects * capacity_.max_hull_vertices;

  classes_.assign(pixel_count_, kBackground);
  empty_classes_.assign(pixel_count_, kBackground);
  mask_.assign(pixel_count_, 0);
  range_.assign(pixel_count_, 0.0f);
  if (depth_) {
    valid_.assign(pixel_count_, 0);
    zero_range_.assign(pixel_count_, 0.0f);
    amplitude_.assign(pixel_count_, kNoAmplitude);
    thresholds_.assign(pixel_count_, 0.0f);
    sample_amplitude_.assign(capacity_.max_pixels, 0.0f);
  } else {
    bayer_.assign(pixel_count_, 0);
  }
  objects_.resize(capacity_.max_objects);
  pixels_.resize(capacity_.max_pixels);
  points_.resize(
      std::max<std::size_t>(point_limits_.max_total_points, hull_limits_.max_total_points));
  hull_points_.resize(capacity_.max_hull_vertices);
  row_lo_.assign(static_cast<std::size_t>(height_), 0);
  row_hi_.assign(static_cast<std::size_t>(height_), -1);
  fill_points_.resize(2 * static_cast<std::size_t>(height_));
  fill_hull_.resize(fill_points_.size() + 1);

  // Level-4 hull pool: a hull of V points has at most V vertices and 2V - 4 faces (flat: V + 2,
  // one point: 6 planes).
  const std::size_t vcap = capacity_.max_hull_vertices;
  const std::size_t pcap = 2 * vcap + 6;
  hull_vertex_store_.resize(capacity_.max_objects * vcap);
  hull_plane_store_.resize(capacity_.max_objects * pcap);
  hull_pool_.reserve(capacity_.max_objects);
  for (std::size_t i = 0; i < capacity_.max_objects; ++i) {
    hull_pool_.push_back(std::make_unique<geo::SpanPolytope>(
        std::span<geo::Vec3>(hull_vertex_store_).subspan(i * vcap, vcap),
        std::span<geo::Plane>(hull_plane_store_).subspan(i * pcap, pcap)));
  }
  whole_volume_.set_aabb(volume_);
  // + the blind-layer pieces of a depth camera whose background is learned here (level 0).
  pieces_.resize(pipeline_hull_capacity(capacity_.pipeline, width_, height_) +
                 capacity_.max_objects + pipeline::kMaxUnseenPieces + 1 +
                 static_cast<std::size_t>(pipeline::BlindLayerParams{}.max_pieces));
}

CameraCompleter::~CameraCompleter() = default;

// --- background (level 0) ----------------------------------------------------------------------

int CameraCompleter::learning_frames() const {
  return pipe_->learning_frames();
}

bool CameraCompleter::learn(std::span<const std::byte> raw_payload) {
  wire::RawImageInfo info;
  const wire::Error e =
      depth_
          ? wire::decode_raw_image(raw_payload, image_limits_, info, range_, valid_, amplitude_, {})
          : wire::decode_raw_image(raw_payload, image_limits_, info, {}, {}, bayer_);
  CompletionError ce = CompletionError::kOk;
  if (e != wire::Error::kOk) {
    ce = from_wire(e);
  } else if (info.frame.camera != (depth_ ? wire::CameraKind::kDepth : wire::CameraKind::kColour)) {
    ce = CompletionError::kWrongCameraKind;
  } else if (info.width != width_ || info.height != height_ ||
             (counters_.learned_frames > 0 && info.has_amplitude != learned_amplitude_)) {
    // Every training frame with amplitude, or none (the learner's rule; refused, not thrown).
    ce = CompletionError::kShapeMismatch;
  } else if ((info.frame.flags & wire::frame_flag::kDegraded) != 0 || pipe_->background_learned() ||
             pipe_->learning_done()) {
    ce = CompletionError::kNotLearned;  // not a frame to learn from, or learning is over
  }
  if (ce != CompletionError::kOk) {
    error_ = ce;
    ++counters_.refused_learning;
    return false;
  }
  if (depth_) {
    learned_amplitude_ = info.has_amplitude;
    pipe_->learn(pipeline::DepthFrame{
        width_, height_, range_, valid_,
        info.has_amplitude ? std::span<const float>(amplitude_) : std::span<const float>{}});
  } else {
    pipe_->learn(pipeline::BayerFrame{width_, height_, bayer_});
  }
  ++counters_.learned_frames;
  error_ = CompletionError::kOk;
  return true;
}

bool CameraCompleter::learning_done() const {
  return pipe_->background_learned() || pipe_->learning_done();
}

void CameraCompleter::finish_learning() {
  pipe_->finish_learning();
}

bool CameraCompleter::background_learned() const {
  return pipe_->background_learned();
}

// --- common ------------------------------------------------------------------------------------

pipeline::FrameMeta CameraCompleter::meta_for(std::uint64_t capture_ns, bool corrupt) const {
  pipeline::FrameMeta m;
  m.frame_number = frame_.frame_number;
  m.capture_ns = capture_ns;
  m.corrupt = corrupt;
  return m;
}

bool CameraCompleter::check_frame(const wire::FrameInfo& f, CompletionError& e) const {
  if (f.camera != (depth_ ? wire::CameraKind::kDepth : wire::CameraKind::kColour)) {
    e = CompletionError::kWrongCameraKind;
    return false;
  }
  // Its capture stamp is the camera's own clock (PROTOCOL.md 5.8): the fusion could not grow its
  // pieces by their true age, nor pick the robot state they were seen with.
  if ((f.flags & wire::frame_flag::kNotSynchronised) != 0) {
    e = CompletionError::kNotSynchronised;
    return false;
  }
  return true;
}

bool CameraCompleter::thresholds_known(const wire::FrameInfo& f) const {
  // Only with the thresholds the frame was segmented with, else its blind layer would be
  // claimed free (PROTOCOL.md 5.9). Colour cameras have none.
  return !depth_ || (f.thresholds != 0 && f.thresholds == thresholds_generation_);
}

// --- foreground thresholds (depth) -------------------------------------------------------------

bool CameraCompleter::set_thresholds(std::span<const std::byte> payload) {
  wire::ThresholdsInfo info;
  wire::Error e = wire::Error::kBadValue;
  if (depth_) e = wire::decode_thresholds(payload, image_limits_, info, {});
  CompletionError ce = depth_ ? from_wire(e) : CompletionError::kWrongCameraKind;
  if (e == wire::Error::kOk && (info.width != width_ || info.height != height_)) {
    ce = CompletionError::kShapeMismatch;
  } else if (e == wire::Error::kOk) {
    (void)wire::decode_thresholds(payload, image_limits_, info, thresholds_);
    if (pipe_->adopt_thresholds(thresholds_)) {
      thresholds_generation_ = info.generation;
      ++counters_.thresholds_received;
      return true;
    }
    ce = CompletionError::kShapeMismatch;
  }
  // A bad thresholds message changes nothing: the kept ones (if any) still name their generation.
  thresholds_error_ = ce;
  ++counters_.thresholds_refused;
  return false;
}

void CameraCompleter::forget_thresholds() {
  pipe_->forget_thresholds();
  thresholds_generation_ = 0;
}

const fusion::CameraOccupancy& CameraCompleter::safe_state(int level, std::uint64_t capture_ns,
                                                           CompletionError e) {
  error_ = e;
  // No distance of an earlier frame survives into this one (0: the safe value, if it is used).
  distance_ = wire::MinimumDistance{};
  ++counters_.safe_states;
  switch (e) {
    case CompletionError::kMalformed:
      ++counters_.malformed;
      break;
    case CompletionError::kCapacity:
      ++counters_.capacity;
      break;
    case CompletionError::kWrongCameraKind:
      ++counters_.wrong_kind;
      break;
    case CompletionError::kShapeMismatch:
      ++counters_.shape;
      break;
    case CompletionError::kUnsupportedType:
      ++counters_.unsupported;
      break;
    case CompletionError::kNotLearned:
      ++counters_.not_learned;
      break;
    case CompletionError::kNoRobotState:
      ++counters_.no_robot_state;
      break;
    case CompletionError::kPoolOverflow:
      ++counters_.pool_overflow;
      break;
    case CompletionError::kNoThresholds:
      ++counters_.no_thresholds;
      break;
    case CompletionError::kNotSynchronised:
      ++counters_.not_synchronised;
      break;
    case CompletionError::kOk:
      break;
  }
  pieces_[0] = {&whole_volume_, fusion::PieceKind::kUnseen, whole_volume_.bounds()};
  occupancy_ = fusion::CameraOccupancy{};
  occupancy_.camera_id = camera_id_;
  occupancy_.level = level;
  occupancy_.capture_ns = capture_ns;
  occupancy_.robot_sequence = wire::kNoRobotState;
  occupancy_.pieces = std::span<const fusion::Piece>(pieces_.data(), 1);
  occupancy_.degraded = true;
  occupancy_.valid = false;
  return occupancy_;
}

bool CameraCompleter::push(std::size_t& n, const geo::Polytope* hull, fusion::PieceKind kind) {
  if (hull == nullptr || hull->empty() || n + 1 >= pieces_.size()) return false;
  pieces_[n++] = {hull, kind, hull->bounds()};
  return true;
}

const fusion::CameraOccupancy& CameraCompleter::finish(int level, std::uint64_t capture_ns,
                                                       std::size_t n, bool degraded) {
  error_ = CompletionError::kOk;
  occupancy_.camera_id = camera_id_;
  occupancy_.level = level;
  occupancy_.capture_ns = capture_ns;
  occupancy_.pieces = std::span<const fusion::Piece>(pieces_.data(), n);
  occupancy_.degraded = degraded;
  occupancy_.valid = true;
  if (degraded) ++counters_.degraded;
  return occupancy_;
}

// The pipeline's occupancy (levels 0..3) as pieces.
const fusion::CameraOccupancy& CameraCompleter::from_pipeline(int level, std::uint64_t capture_ns,
                                                              const pipeline::FrameResult& r) {
  const pipeline::Occupancy& occ = pipe_->occupancy();
  if (!r.ok || !occ.ok) return safe_state(level, capture_ns, CompletionError::kShapeMismatch);
  segmentation_ = r.classes;
  std::size_t n = 0;
  bool degraded =
      (frame_.flags & (wire::frame_flag::kDegraded | wire::frame_flag::kCapacityOverflow)) != 0 ||
      (occ.info.flags & (wire::frame_flag::kDegraded | wire::frame_flag::kCapacityOverflow)) != 0;
  for (std::size_t i = 0; i < occ.hulls.size(); ++i) {
    const geo::Polytope* h = occ.hulls[i];
    if (h != nullptr && h->empty()) {  // cannot happen (safe-state cones); never dropped silently
      degraded = true;
      if (!push(n, &whole_volume_, fusion::PieceKind::kUnseen))
        return safe_state(level, capture_ns, CompletionError::kPoolOverflow);
      continue;
    }
    if (!push(n, h, piece_kind(occ.kinds[i])))
      return safe_state(level, capture_ns, CompletionError::kPoolOverflow);
  }
  occupancy_.robot_sequence = occ.info.robot_state_sequence;
  if (occ.info.robot_state_sequence == wire::kNoRobotState) ++counters_.robot_skipped;
  return finish(level, capture_ns, n, degraded);
}

bool CameraCompleter::virtual_part(std::uint64_t capture_ns, const pipeline::RobotJoints* robot,
                                   std::size_t& n) {
  const pipeline::ImageView<const std::uint8_t> empty(width_, height_, empty_classes_);
  const pipeline::ImageView<const float> range =
      depth_ ? pipeline::ImageView<const float>(width_, height_, zero_range_)
             : pipeline::ImageView<const float>{};
  const pipeline::FrameResult& r =
      pipe_->complete_virtual(empty, range, meta_for(capture_ns, false), robot);
  const pipeline::Occupancy& occ = pipe_->occupancy();
  if (!r.ok || !occ.ok) return false;
  for (std::size_t i = 0; i < occ.hulls.size(); ++i) {
    if (!push(n, occ.hulls[i], piece_kind(occ.kinds[i]))) return false;
  }
  occupancy_.robot_sequence = occ.info.robot_state_sequence;
  return true;
}

// --- per level ---------------------------------------------------------------------------------

const fusion::CameraOccupancy& CameraCompleter::complete(wire::PayloadType type,
                                                         std::span<const std::byte> payload,
                                                         std::uint64_t capture_ns,
                                                         const pipeline::RobotJoints* robot) {
  switch (type) {
    case wire::PayloadType::kRawImage:
      return complete_raw(payload, capture_ns, robot);
    case wire::PayloadType::kSegmentationImage:
      return complete_segmentation(payload, capture_ns, robot);
    case wire::PayloadType::kObjectPixels:
      return complete_pixels(payload, capture_ns, robot);
    case wire::PayloadType::kObjectPoints:
      return complete_points(payload, capture_ns, robot);
    case wire::PayloadType::kHullVertices:
      return complete_hulls(payload, capture_ns, robot);
    case wire::PayloadType::kMinimumDistance:
      return complete_distance(payload, capture_ns, robot);
    default:
      break;
  }
  ++counters_.frames;
  segmentation_ = {};
  return safe_state(-1, capture_ns, CompletionError::kUnsupportedType);
}

const fusion::CameraOccupancy& CameraCompleter::complete_raw(std::span<const std::byte> payload,
                                                             std::uint64_t capture_ns,
                                                             const pipeline::RobotJoints* robot) {
  ++counters_.frames;
  segmentation_ = {};
  wire::RawImageInfo info;
  const wire::Error e =
      depth_ ? wire::decode_raw_image(payload, image_limits_, info, range_, valid_, amplitude_, {})
             : wire::decode_raw_image(payload, image_limits_, info, {}, {}, bayer_);
  if (e != wire::Error::kOk) return safe_state(0, capture_ns, from_wire(e));
  CompletionError ce = CompletionError::kOk;
  if (!check_frame(info.frame, ce)) return safe_state(0, capture_ns, ce);
  if (info.width != width_ || info.height != height_)
    return safe_state(0, capture_ns, CompletionError::kShapeMismatch);
  frame_ = info.frame;
  if (!pipe_->background_learned()) return safe_state(0, capture_ns, CompletionError::kNotLearned);
  // At level 0 the camera flags a frame degraded only when it is corrupt (nothing else is
  // computed there): every ray unseen.
  const bool corrupt = (info.frame.flags & wire::frame_flag::kDegraded) != 0;
  const pipeline::FrameMeta meta = meta_for(capture_ns, corrupt);
  // The amplitude feeds A.a's amplitude cue (a background learned with amplitude refuses a frame
  // without: the safe state) and B.a's noise model, as at the camera.
  const std::span<const float> amplitude =
      info.has_amplitude ? std::span<const float>(amplitude_) : std::span<const float>{};
  const pipeline::FrameResult& r =
      depth_ ? pipe_->complete(pipeline::DepthFrame{width_, height_, range_, valid_, amplitude},
                               meta, robot)
             : pipe_->complete(pipeline::BayerFrame{width_, height_, bayer_}, meta, robot);
  return from_pipeline(0, capture_ns, r);
}

const fusion::CameraOccupancy& CameraCompleter::complete_segmentation(
    std::span<const std::byte> payload, std::uint64_t capture_ns,
    const pipeline::RobotJoints* robot) {
  ++counters_.frames;
  segmentation_ = {};
  wire::SegmentationInfo info;
  const wire::Error e =
      depth_ ? wire::decode_segmentation(payload, image_limits_, info, mask_, range_, valid_,
                                         amplitude_)
             : wire::decode_segmentation(payload, image_limits_, info, mask_, {}, {});
  if (e != wire::Error::kOk) return safe_state(1, capture_ns, from_wire(e));
  CompletionError ce = CompletionError::kOk;
  if (!check_frame(info.frame, ce)) return safe_state(1, capture_ns, ce);
  if (info.width != width_ || info.height != height_)
    return safe_state(1, capture_ns, CompletionError::kShapeMismatch);
  if (!thresholds_known(info.frame))
    return safe_state(1, capture_ns, CompletionError::kNoThresholds);
  frame_ = info.frame;
  // A degraded level-1 frame may be a corrupt one, whose segmentation the camera set all
  // invalid (the mask then says nothing): every ray unseen. (Colour: also a clamped gain.)
  const bool corrupt = (info.frame.flags & wire::frame_flag::kDegraded) != 0;
  for (std::size_t i = 0; i < pixel_count_; ++i) {
    const bool invalid = depth_ && valid_[i] == 0;
    classes_[i] = invalid ? kInvalid : (mask_[i] != 0 ? kForeground : kBackground);
  }
  const pipeline::ImageView<const std::uint8_t> cls(width_, height_, classes_);
  const pipeline::ImageView<const float> range =
      depth_ ? pipeline::ImageView<const float>(width_, height_, range_)
             : pipeline::ImageView<const float>{};
  const pipeline::FrameResult& r = pipe_->complete(cls, range, amplitude_view(info.has_amplitude),
                                                   meta_for(capture_ns, corrupt), robot);
  return from_pipeline(1, capture_ns, r);
}

// Every pixel centre inside the convex hull of `pixels` (a superset of them), for an object that
// may carry only its silhouette corners. Detected: kForeground with `range` where the pixel is
// not already invalid; unseen: kInvalid. O(pixels + rows x box width).
void CameraCompleter::fill_silhouette(std::span<const wire::PixelSample> pixels, bool detected,
                                      float range) {
  int y0 = height_, y1 = -1;
  for (const wire::PixelSample& p : pixels) {
    const auto y = static_cast<std::size_t>(p.y);
    if (row_lo_[y] > row_hi_[y]) {
      row_lo_[y] = p.x;
      row_hi_[y] = p.x;
    } else {
      row_lo_[y] = std::min<std::int32_t>(row_lo_[y], p.x);
      row_hi_[y] = std::max<std::int32_t>(row_hi_[y], p.x);
    }
    y0 = std::min<int>(y0, p.y);
    y1 = std::max<int>(y1, p.y);
  }
  std::size_t m = 0;
  int x0 = width_, x1 = -1;
  for (int y = y0; y <= y1; ++y) {
    const auto yi = static_cast<std::size_t>(y);
    if (row_lo_[yi] > row_hi_[yi]) continue;
    fill_points_[m++] = {row_lo_[yi], y};
    fill_points_[m++] = {row_hi_[yi], y};
    x0 = std::min<int>(x0, row_lo_[yi]);
    x1 = std::max<int>(x1, row_hi_[yi]);
    row_lo_[yi] = 0;
    row_hi_[yi] = -1;
  }
  if (m == 0) return;
  const std::size_t corners =
      geo::hull2d(std::span<geo::Pixel>(fill_points_.data(), m), fill_hull_);
  const std::span<const geo::Pixel> sil(fill_hull_.data(), corners);
  for (int y = y0; y <= y1; ++y) {
    // The row's inside interval: the polygon's edges cut the row at xl..xr (convex); widened by
    // a hair, then trimmed with the exact test (1-2 corners: the box row, trimmed the same way).
    int a = x0, b = x1;
    if (corners >= 3) {
      double xl = std::numeric_limits<double>::infinity(), xr = -xl;
      for (std::size_t c = 0; c < corners; ++c) {
        const geo::Pixel& p = sil[c];
        const geo::Pixel& q = sil[(c + 1) % corners];
        if ((p.y < y && q.y < y) || (p.y > y && q.y > y)) continue;
        if (p.y == q.y) {
          xl = std::min<double>({xl, static_cast<double>(p.x), static_cast<double>(q.x)});
          xr = std::max<double>({xr, static_cast<double>(p.x), static_cast<double>(q.x)});
          continue;
        }
        const double x = p.x + static_cast<double>(y - p.y) * (q.x - p.x) / (q.y - p.y);
        xl = std::min(xl, x);
        xr = std::max(xr, x);
      }
      if (!(xl <= xr)) continue;
      a = std::max(x0, static_cast<int>(std::ceil(xl - 1e-6)));
      b = std::min(x1, static_cast<int>(std::floor(xr + 1e-6)));
    }
    while (a <= b && !pipeline::inside_silhouette(sil, a, y))
      ++a;
    while (b >= a && !pipeline::inside_silhouette(sil, b, y))
      --b;
    for (int x = a; x <= b; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                            static_cast<std::size_t>(x);
      if (!detected) {
        classes_[i] = kInvalid;
      } else if (classes_[i] == kBackground) {
        classes_[i] = kForeground;
        range_[i] = range;
        if (depth_) amplitude_[i] = kNoAmplitude;
      } else if (classes_[i] == kForeground) {
        range_[i] = (range_[i] > 0.0f && range > 0.0f) ? std::min(range_[i], range) : 0.0f;
      }
    }
  }
}

bool CameraCompleter::rebuild_segmentation(std::size_t objects, bool amplitude) {
  std::fill(classes_.begin(), classes_.end(), kBackground);
  std::fill(range_.begin(), range_.end(), 0.0f);
  // Only foreground pixels' amplitude matters (B.a); every one gets its listed value below.
  if (depth_) std::fill(amplitude_.begin(), amplitude_.end(), kNoAmplitude);
  // Pass 0: unseen regions (kInvalid); pass 1: detected objects (and anything else a camera
  // may send: robot-kind objects are re-examined by B.a here) over them.
  for (int pass = 0; pass < 2; ++pass) {
    std::size_t first = 0;
    for (std::size_t k = 0; k < objects; ++k) {
      const wire::ObjectEntry& e = objects_[k];
      const std::span<const wire::PixelSample> px(pixels_.data() + first, e.count);
      first += e.count;
      const bool unseen = e.kind == wire::ObjectKind::kUnseen;
      if (unseen != (pass == 0)) continue;
      for (const wire::PixelSample& p : px) {
        if (p.x >= width_ || p.y >= height_) return false;
      }
      const bool detected = !unseen;
      float min_range = std::numeric_limits<float>::infinity();
      for (std::size_t j = 0; j < px.size(); ++j) {
        const wire::PixelSample& p = px[j];
        const std::size_t i = static_cast<std::size_t>(p.y) * static_cast<std::size_t>(width_) +
                              static_cast<std::size_t>(p.x);
        if (!detected) {
          classes_[i] = kInvalid;
          continue;
        }
        const float r = depth_ && std::isfinite(p.range) && p.range > 0.0f ? p.range : 0.0f;
        min_range = r > 0.0f ? std::min(min_range, r) : 0.0f;
        // The pixel's amplitude as the camera measured it (without: the conservative value).
        const float a = amplitude ? sample_amplitude_[first - e.count + j] : kNoAmplitude;
        if (classes_[i] == kForeground) {  // in two objects (overflow merge): nearer, 0 sticky
          range_[i] = (range_[i] > 0.0f && r > 0.0f) ? std::min(range_[i], r) : 0.0f;
          if (depth_) amplitude_[i] = std::max(amplitude_[i], a);  // narrower tolerance
        } else {
          classes_[i] = kForeground;
          range_[i] = r;
          if (depth_) amplitude_[i] = a;
        }
      }
      if ((e.flags & wire::object_flag::kMerged) != 0) fill_silhouette(px, detected, min_range);
    }
  }
  return true;
}

const fusion::CameraOccupancy& CameraCompleter::from_rebuilt(int level, std::uint64_t capture_ns,
                                                             std::size_t objects, bool amplitude,
                                                             const pipeline::RobotJoints* robot) {
  if (!rebuild_segmentation(objects, amplitude))
    return safe_state(level, capture_ns, CompletionError::kShapeMismatch);
  const pipeline::ImageView<const std::uint8_t> cls(width_, height_, classes_);
  const pipeline::ImageView<const float> range =
      depth_ ? pipeline::ImageView<const float>(width_, height_, range_)
             : pipeline::ImageView<const float>{};
  const pipeline::FrameResult& r =
      pipe_->complete(cls, range, amplitude_view(amplitude), meta_for(capture_ns, false), robot);
  return from_pipeline(level, capture_ns, r);
}

pipeline::ImageView<const float> CameraCompleter::amplitude_view(bool has_amplitude) const {
  if (!depth_ || !has_amplitude) return {};
  return pipeline::ImageView<const float>(width_, height_, amplitude_);
}

const fusion::CameraOccupancy& CameraCompleter::complete_pixels(
    std::span<const std::byte> payload, std::uint64_t capture_ns,
    const pipeline::RobotJoints* robot) {
  ++counters_.frames;
  segmentation_ = {};
  wire::ObjectPixelsInfo info;
  const wire::Error e = wire::decode_object_pixels(payload, pixel_limits_, info, objects_, pixels_,
                                                   sample_amplitude_);
  if (e != wire::Error::kOk) return safe_state(2, capture_ns, from_wire(e));
  CompletionError ce = CompletionError::kOk;
  if (!check_frame(info.frame, ce)) return safe_state(2, capture_ns, ce);
  if (info.width != width_ || info.height != height_)
    return safe_state(2, capture_ns, CompletionError::kShapeMismatch);
  if (!thresholds_known(info.frame))
    return safe_state(2, capture_ns, CompletionError::kNoThresholds);
  frame_ = info.frame;
  return from_rebuilt(2, capture_ns, info.object_count, info.has_amplitude, robot);
}

const fusion::CameraOccupancy& CameraCompleter::complete_points(
    std::span<const std::byte> payload, std::uint64_t capture_ns,
    const pipeline::RobotJoints* robot) {
  ++counters_.frames;
  segmentation_ = {};
  wire::ObjectPointsInfo info;
  // One amplitude per pair: the pair's recovered pixel below has the same index.
  const wire::Error e = wire::decode_object_points(payload, point_limits_, info, objects_, points_,
                                                   sample_amplitude_);
  if (e != wire::Error::kOk) return safe_state(3, capture_ns, from_wire(e));
  CompletionError ce = CompletionError::kOk;
  if (!check_frame(info.frame, ce)) return safe_state(3, capture_ns, ce);
  if (!thresholds_known(info.frame))
    return safe_state(3, capture_ns, CompletionError::kNoThresholds);
  frame_ = info.frame;
  // Each pair back to its pixel (far point projected, rounded) and range (level-2 form).
  const geo::Vec3 f = camera_.focal_point();
  std::size_t in = 0, out = 0;
  for (std::size_t k = 0; k < info.object_count; ++k) {
    wire::ObjectEntry& entry = objects_[k];
    if (entry.count % 2 != 0) return safe_state(3, capture_ns, CompletionError::kShapeMismatch);
    const bool measured = depth_ && entry.kind != wire::ObjectKind::kUnseen;
    for (std::uint32_t j = 0; j < entry.count; j += 2, in += 2) {
      const wire::Point3f& a = points_[in];
      const wire::Point3f& b = points_[in + 1];
      const geo::Vec3 p0(a.x, a.y, a.z), p1(b.x, b.y, b.z);
      const std::optional<geo::Vec2> px = camera_.project(p1);
      if (!px) return safe_state(3, capture_ns, CompletionError::kShapeMismatch);
      const double xr = std::floor(px->x() + 0.5), yr = std::floor(px->y() + 0.5);
      if (!(xr >= 0.0 && xr < width_ && yr >= 0.0 && yr < height_))
        return safe_state(3, capture_ns, CompletionError::kShapeMismatch);
      wire::PixelSample s;
      s.x = static_cast<std::uint16_t>(xr);
      s.y = static_cast<std::uint16_t>(yr);
      if (measured) {
        const double range = (p0 - f).norm();
        const pipeline::PixelRay& ray = rays_->ray(s.x, s.y);
        // At the ray's entry: perhaps a whole ray (no usable range): unknown depth.
        const bool at_entry = std::abs(range - ray.t_enter) <= 1e-5 * std::max(1.0, range);
        s.range = at_entry ? 0.0f : static_cast<float>(range);
      }
      pixels_[out++] = s;
    }
    entry.count /= 2;
  }
  return from_rebuilt(3, capture_ns, info.object_count, info.has_amplitude, robot);
}

const fusion::CameraOccupancy& CameraCompleter::complete_hulls(std::span<const std::byte> payload,
                                                               std::uint64_t capture_ns,
                                                               const pipeline::RobotJoints* robot) {
  ++counters_.frames;
  segmentation_ = {};
  wire::ObjectPointsInfo info;
  const wire::Error e = wire::decode_hull_vertices(payload, hull_limits_, info, objects_, points_);
  if (e != wire::Error::kOk) return safe_state(4, capture_ns, from_wire(e));
  CompletionError ce = CompletionError::kOk;
  if (!check_frame(info.frame, ce)) return safe_state(4, capture_ns, ce);
  if (!thresholds_known(info.frame))
    return safe_state(4, capture_ns, CompletionError::kNoThresholds);
  frame_ = info.frame;
  // B.a here: the robot's shadow cones (and the outside pieces) first.
  std::size_t n = 0;
  occupancy_.robot_sequence = wire::kNoRobotState;
  if (!virtual_part(capture_ns, robot, n))
    return safe_state(4, capture_ns, CompletionError::kPoolOverflow);
  const std::size_t virtual_end = n;
  if (occupancy_.robot_sequence == wire::kNoRobotState) ++counters_.robot_skipped;
  bool degraded =
      (frame_.flags & (wire::frame_flag::kDegraded | wire::frame_flag::kCapacityOverflow)) != 0;
  const double tol = settings_.shadow_tolerance_m;
  std::size_t first = 0;
  for (std::size_t k = 0; k < info.object_count; ++k) {
    const wire::ObjectEntry& entry = objects_[k];
    for (std::uint32_t j = 0; j < entry.count; ++j) {
      const wire::Point3f& p = points_[first + j];
      hull_points_[j] = geo::Vec3(p.x, p.y, p.z);
    }
    first += entry.count;
    geo::Polytope& hull = *hull_pool_[k];
    const geo::HullStatus hs = geo::hull3d(
        std::span<const geo::Vec3>(hull_points_.data(), entry.count), hull_scratch_, hull);
    if (hs == geo::HullStatus::kOverflow) degraded = true;
    if (hull.empty()) {  // invalid input cannot pass the decoder; never dropped silently
      degraded = true;
      if (!push(n, &whole_volume_, fusion::PieceKind::kUnseen))
        return safe_state(4, capture_ns, CompletionError::kPoolOverflow);
      continue;
    }
    fusion::PieceKind kind = fusion::PieceKind::kUnseen;
    // Which camera hulls may be the robot's (file comment, level 4 robot rule): its robot parts;
    // a colour camera's detected objects when it ran no B.a (no robot state).
    const bool may_be_robot = entry.kind == wire::ObjectKind::kRobot ||
                              (!depth_ && frame_.robot_state_sequence == wire::kNoRobotState);
    if (entry.kind != wire::ObjectKind::kUnseen) {
      kind = fusion::PieceKind::kUnknown;
      for (std::size_t s = 0;
           s < virtual_end && may_be_robot && kind == fusion::PieceKind::kUnknown; ++s) {
        if (pieces_[s].kind != fusion::PieceKind::kRobotShadow) continue;
        const geo::Polytope& cone = *pieces_[s].hull;
        bool inside = true;
        for (const geo::Vec3& v : hull.vertices()) {
          if (!cone.contains(v, tol)) {
            inside = false;
            break;
          }
        }
        if (inside) kind = fusion::PieceKind::kRobotShadow;
      }
      ++(kind == fusion::PieceKind::kRobotShadow ? counters_.shadow_hulls
                                                 : counters_.unknown_hulls);
    }
    if (!push(n, &hull, kind)) return safe_state(4, capture_ns, CompletionError::kPoolOverflow);
  }
  return finish(4, capture_ns, n, degraded);
}

const fusion::CameraOccupancy& CameraCompleter::complete_distance(
    std::span<const std::byte> payload, std::uint64_t capture_ns,
    const pipeline::RobotJoints* robot) {
  ++counters_.frames;
  segmentation_ = {};
  wire::MinimumDistance d;
  const wire::Error e = wire::decode_minimum_distance(payload, d);
  if (e != wire::Error::kOk) return safe_state(5, capture_ns, from_wire(e));
  CompletionError ce = CompletionError::kOk;
  if (!check_frame(d.frame, ce)) return safe_state(5, capture_ns, ce);
  frame_ = d.frame;
  distance_ = d;
  std::size_t n = 0;
  occupancy_.robot_sequence = wire::kNoRobotState;
  if (!virtual_part(capture_ns, robot, n))
    return safe_state(5, capture_ns, CompletionError::kPoolOverflow);
  // Without the robot's shadow the plausibility check has nothing to check against.
  if (occupancy_.robot_sequence == wire::kNoRobotState)
    return safe_state(5, capture_ns, CompletionError::kNoRobotState);
  const bool degraded =
      (frame_.flags & (wire::frame_flag::kDegraded | wire::frame_flag::kCapacityOverflow)) != 0;
  return finish(5, capture_ns, n, degraded);
}

}  // namespace vigil::completion
