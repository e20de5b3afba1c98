#pragma once
// The reference per-camera pipeline of bench_camera_pipeline.cpp: the paper's steps up to level 5
// built from the libraries issue 3 names, to measure ours against in the same run (host only:
// OpenCV, qhull, FCL).
//
//   A.a  depth: cv::compare of the range with the per-pixel threshold (background - margin, from
//        the same learned model as ours), the amplitude band (cv::compare x2), validity, 3x3
//        closing; colour: cv::cvtColor(COLOR_BayerBG2BGR) of the frame (the background is
//        demosaiced once at start-up), global gain from cv::mean (the simulator's illumination
//        drifts by 3 %), cv::absdiff, a per-channel threshold, cv::max of the channels, closing.
//   B.a  forward kinematics, then per robot primitive its end spheres (box: corners) sampled
//        on their silhouette circles, cv::projectPoints, cv::convexHull, cv::fillConvexPoly into
//        the robot mask, grown by the same cover as ours; foreground inside it is the robot's.
//   A.b  cv::connectedComponentsWithStats (8-connectivity, CCL_DEFAULT), then each
//        component's pixel list (one pass over the label image).
//   A.c  every object pixel lifted to its near / measured and far point (plain loop over a ray
//        table computed once with cv::undistortPoints).
//   A.d  qhull ("qhull Qt": triangulated, as FCL's Convex wants faces) of each object's lifted
//        points, its vertices and triangles extracted; cv::convexHull of the pixel coordinates
//        for the silhouette.
//   C.b  fcl::Convex from each qhull output, fcl::distance of every robot primitive (capsule,
//        sphere, box: FCL's own shapes) to every hull, GST_LIBCCD with the tight tolerance of
//        the geometry oracle; the minimum.
//
// It does less than ours in places (see the benchmark's report): no unseen space (invalid rays,
// outside the view volume), no robot shadow cones, no range test in B.a, and an object whose
// points qhull rejects (flat: one row of pixels) has no hull and no distance.
// Start-up allocates; process() allocates as the libraries do (counted by the benchmark).
#include <fcl/fcl.h>
#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <span>
#include <stdexcept>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/types.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/colour_background.hpp"
#include "shared/pipeline/depth_background.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::pipeline::test {

// Stage marks of one reference frame, in the order of pipeline::Stage (kLift used here).
struct ReferenceTimes {
  std::array<double, static_cast<std::size_t>(Stage::kCount)> stage_ms{};
  double ccl_ms = 0.0;     // A.b: connectedComponentsWithStats alone
  double qhull_ms = 0.0;   // A.d: qhull runs alone (the rest: cv::convexHull)
  double convex_ms = 0.0;  // C.b: building the fcl::Convex (the rest: fcl::distance)
};

// What one reference frame found.
struct ReferenceResult {
  int components = 0;          // unknown objects (connected components)
  long foreground_pixels = 0;  // unknown foreground pixels (after B.a)
  long lifted_points = 0;
  int hulls = 0;           // qhull succeeded
  int qhull_failures = 0;  // qhull rejected the point set (no hull, no distance)
  int fcl_pairs = 0;
  double distance = std::numeric_limits<double>::infinity();
};

class ReferencePipeline {
 public:
  // Depth camera: thresholds from the learned model as DepthSegmenter computes them.
  ReferencePipeline(const cam::CameraModel& camera, const robot::KinematicModel& robot,
                    const geo::Aabb& volume, const DepthBackgroundModel& model, double cover_px)
      : ReferencePipeline(camera, robot, volume, cover_px) {
    const DepthSegmentParams p;
    const DepthSegmenter ours(model, p);
    thr_.create(h_, w_, CV_32F);
    lo_.create(h_, w_, CV_32F);
    hi_.create(h_, w_, CV_32F);
    for (std::size_t i = 0; i < n_; ++i) {
      const int j = static_cast<int>(i);
      thr_.at<float>(j) =
          std::min(ours.foreground_threshold()[i], std::numeric_limits<float>::max());
      const float tol = p.amplitude_k_sigma * model.amplitude_sigma[i] +
                        p.amplitude_rel_tolerance * model.amplitude[i];
      lo_.at<float>(j) = model.known(i) ? model.amplitude[i] - tol : -1e30f;
      hi_.at<float>(j) = model.known(i) ? model.amplitude[i] + tol : 1e30f;
    }
  }

  // Colour camera: the background mosaic demosaiced once.
  ReferencePipeline(const cam::CameraModel& camera, const robot::KinematicModel& robot,
                    const geo::Aabb& volume, const ColourBackgroundModel& model, double cover_px)
      : ReferencePipeline(camera, robot, volume, cover_px) {
    cv::Mat bg_raw(h_, w_, CV_8U);
    for (std::size_t i = 0; i < n_; ++i)
      bg_raw.at<std::uint8_t>(static_cast<int>(i)) =
          cv::saturate_cast<std::uint8_t>(model.mean_dn[i]);
    // OpenCV names Bayer codes after the second row's second and third pixels: RGGB is BayerBG.
    cv::cvtColor(bg_raw, bg_bgr_, cv::COLOR_BayerBG2BGR);
    bg_mean_ = cv::mean(bg_raw)[0];
  }

  ~ReferencePipeline() {
    if (devnull_ != nullptr) std::fclose(devnull_);
  }
  ReferencePipeline(const ReferencePipeline&) = delete;
  ReferencePipeline& operator=(const ReferencePipeline&) = delete;

  // One frame (depth: range, valid, amplitude; colour: raw) at joint vector q. Times into t.
  ReferenceResult process(const DepthFrame* df, const BayerFrame* bf, std::span<const double> q,
                          ReferenceTimes& t) {
    ReferenceResult res;
    auto last = Clock::now();
    const auto lap = [&](Stage s) {
      const auto now = Clock::now();
      t.stage_ms[static_cast<std::size_t>(s)] = ms(last, now);
      last = now;
    };
    // A.a
    if (df != nullptr) {
      const cv::Mat range(h_, w_, CV_32F, const_cast<float*>(df->range_m.data()));
      const cv::Mat amp(h_, w_, CV_32F, const_cast<float*>(df->amplitude.data()));
      const cv::Mat valid(h_, w_, CV_8U, const_cast<std::uint8_t*>(df->valid.data()));
      cv::compare(range, thr_, fg_, cv::CMP_LT);
      cv::compare(amp, lo_, above_, cv::CMP_GE);
      cv::compare(amp, hi_, below_, cv::CMP_LE);
      cv::bitwise_and(above_, below_, above_);  // inside the band: background by amplitude
      cv::bitwise_not(above_, above_);
      cv::bitwise_or(fg_, above_, fg_);
      cv::compare(valid, 0, valid_, cv::CMP_NE);
      cv::bitwise_and(fg_, valid_, fg_);
    } else {
      const cv::Mat raw(h_, w_, CV_8U, const_cast<std::uint8_t*>(bf->raw.data()));
      cv::cvtColor(raw, bgr_, cv::COLOR_BayerBG2BGR);
      const double gain = cv::mean(raw)[0] / bg_mean_;
      bg_bgr_.convertTo(scaled_, -1, gain);
      cv::absdiff(bgr_, scaled_, diff_);
      cv::threshold(diff_, diff_, kColourThresholdDn, 255, cv::THRESH_BINARY);
      cv::split(diff_, channels_);
      cv::max(channels_[0], channels_[1], fg_);
      cv::max(fg_, channels_[2], fg_);
    }
    cv::morphologyEx(fg_, closed_, cv::MORPH_CLOSE, kernel_);
    lap(Stage::kSegment);

    // B.a
    robot::LinkPoses poses;
    if (!robot::forward_kinematics(robot_, q, poses) ||
        !robot::world_geometry(robot_, poses, geometry_)) {
      throw std::runtime_error("reference: robot geometry");
    }
    render_robot();
    cv::subtract(closed_, robot_mask_, unknown_);  // 255 - 255 saturates to 0
    lap(Stage::kVirtualRobot);

    // A.b
    const auto c0 = Clock::now();
    const int labels = cv::connectedComponentsWithStats(unknown_, labels_, stats_, centroids_, 8,
                                                        CV_32S, cv::CCL_DEFAULT);
    t.ccl_ms = ms(c0, Clock::now());
    res.components = labels - 1;
    if (pixel_lists_.size() < static_cast<std::size_t>(labels)) pixel_lists_.resize(labels);
    for (auto& l : pixel_lists_)
      l.clear();
    for (int y = 0; y < h_; ++y) {
      const int* row = labels_.ptr<int>(y);
      for (int x = 0; x < w_; ++x)
        if (row[x] > 0) pixel_lists_[static_cast<std::size_t>(row[x])].emplace_back(x, y);
    }
    lap(Stage::kLabel);

    // A.c
    if (lifted_.size() < static_cast<std::size_t>(labels)) lifted_.resize(labels);
    for (int l = 1; l < labels; ++l) {
      std::vector<coordT>& pts = lifted_[static_cast<std::size_t>(l)];
      pts.clear();
      for (const cv::Point& p : pixel_lists_[static_cast<std::size_t>(l)]) {
        const std::size_t i = static_cast<std::size_t>(p.y) * w_ + static_cast<std::size_t>(p.x);
        const Ray& r = rays_[i];
        double t0 = r.t_enter, t1 = r.t_exit;
        if (df != nullptr) {
          t0 = df->range_m[i];
          t1 = std::max(r.t_exit, t0);
        }
        pts.insert(pts.end(), {origin_.x() + t0 * r.d.x(), origin_.y() + t0 * r.d.y(),
                               origin_.z() + t0 * r.d.z(), origin_.x() + t1 * r.d.x(),
                               origin_.y() + t1 * r.d.y(), origin_.z() + t1 * r.d.z()});
      }
      res.foreground_pixels += static_cast<long>(pts.size() / 6);
      res.lifted_points += static_cast<long>(pts.size() / 3);
    }
    lap(Stage::kLift);

    // A.d
    if (hulls_.size() < static_cast<std::size_t>(labels)) hulls_.resize(labels);
    double qhull_ms = 0.0;
    for (int l = 1; l < labels; ++l) {
      Hull& hull = hulls_[static_cast<std::size_t>(l)];
      const auto q0 = Clock::now();
      hull.ok = run_qhull(lifted_[static_cast<std::size_t>(l)], hull);
      qhull_ms += ms(q0, Clock::now());
      if (hull.ok) {
        ++res.hulls;
      } else {
        ++res.qhull_failures;
      }
      cv::convexHull(pixel_lists_[static_cast<std::size_t>(l)], hull.silhouette);
    }
    t.qhull_ms = qhull_ms;
    lap(Stage::kHull);

    // C.b
    const auto v0 = Clock::now();
    convex_.clear();
    for (int l = 1; l < labels; ++l) {
      const Hull& hull = hulls_[static_cast<std::size_t>(l)];
      if (!hull.ok) continue;
      auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(hull.vertices);
      auto faces = std::make_shared<std::vector<int>>(hull.faces);
      convex_.push_back(
          std::make_shared<fcl::Convexd>(vertices, static_cast<int>(hull.faces.size() / 4), faces));
    }
    t.convex_ms = ms(v0, Clock::now());
    const fcl::Transform3d identity = fcl::Transform3d::Identity();
    for (int i = 0; i < geometry_.count; ++i) {
      const robot::WorldPrimitive& p = geometry_.primitives[static_cast<std::size_t>(i)];
      fcl::Transform3d pose = fcl::Transform3d::Identity();
      if (p.kind == robot::PrimitiveKind::kCapsule) {
        const geo::Vec3 axis = p.capsule.b - p.capsule.a;
        pose.linear() = Eigen::Quaterniond::FromTwoVectors(geo::Vec3::UnitZ(), axis).matrix();
        pose.translation() = 0.5 * (p.capsule.a + p.capsule.b);
      } else if (p.kind == robot::PrimitiveKind::kSphere) {
        pose.translation() = p.sphere.center;
      } else {
        pose = p.box.pose;
      }
      for (const auto& c : convex_) {
        fcl::DistanceResultd result;
        fcl::distance(fcl_robot_[static_cast<std::size_t>(i)].get(), pose, c.get(), identity,
                      request_, result);
        res.distance = std::min(res.distance, std::max(result.min_distance, 0.0));
        ++res.fcl_pairs;
      }
    }
    lap(Stage::kDistance);
    return res;
  }

  // The unknown-object mask of the last frame, for side measurements (CCL variants).
  const cv::Mat& unknown_mask() const { return unknown_; }

  // FCL's shapes of the robot are made once: their sizes do not change, only their poses.
  // Capsules are along z, centred, as fcl::Capsule is.
  static std::shared_ptr<fcl::CollisionGeometryd> fcl_shape(const robot::WorldPrimitive& p) {
    switch (p.kind) {
      case robot::PrimitiveKind::kCapsule:
        return std::make_shared<fcl::Capsuled>(p.capsule.radius,
                                               (p.capsule.b - p.capsule.a).norm());
      case robot::PrimitiveKind::kSphere:
        return std::make_shared<fcl::Sphered>(p.sphere.radius);
      case robot::PrimitiveKind::kBox:
        return std::make_shared<fcl::Boxd>(2.0 * p.box.half_extents);
    }
    return nullptr;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double ms(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  }
  static constexpr double kColourThresholdDn = 12.0;  // ~ ours: 5 sigma of ~2 DN + a few %
  static constexpr int kCirclePoints = 12;            // silhouette polygon of one sphere

  struct Ray {
    geo::Vec3 d = geo::Vec3::Zero();  // unit, world frame
    double t_enter = 0.0, t_exit = 0.0;
  };
  struct Hull {
    bool ok = false;
    std::vector<fcl::Vector3d> vertices;
    std::vector<int> faces;  // FCL layout: 3, i, j, k per triangle
    std::vector<int> remap;  // input point -> vertex index
    std::vector<cv::Point> silhouette;
  };

  ReferencePipeline(const cam::CameraModel& camera, const robot::KinematicModel& robot,
                    const geo::Aabb& volume, double cover_px)
      : camera_(camera),
        robot_(robot),
        w_(camera.intrinsics.width),
        h_(camera.intrinsics.height),
        n_(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_)),
        cover_px_(cover_px) {
    const cam::Intrinsics& in = camera.intrinsics;
    k_ = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    dist_ = (cv::Mat_<double>(1, 5) << in.k1, in.k2, in.p1, in.p2, in.k3);
    origin_ = camera.focal_point();
    const geo::Mat3 r_cw = camera.camera_to_world.linear();
    world_to_camera_ = camera.camera_to_world.inverse();
    const geo::Mat3 r_wc = world_to_camera_.linear();
    cv::Mat r(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        r.at<double>(i, j) = r_wc(i, j);
    cv::Rodrigues(r, rvec_);
    const geo::Vec3 t = world_to_camera_.translation();
    tvec_ = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
    kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    robot_mask_ = cv::Mat::zeros(h_, w_, CV_8U);
    // Ray table: undistorted pixel centres, world direction, the interval inside the monitored
    // volume and the camera's depth of view (else the camera's own interval).
    std::vector<cv::Point2d> pixels, normalised;
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x)
        pixels.emplace_back(x, y);
    cv::undistortPoints(pixels, normalised, k_, dist_);
    rays_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const geo::Vec3 c = geo::Vec3(normalised[i].x, normalised[i].y, 1.0).normalized();
      Ray& ray = rays_[i];
      ray.d = r_cw * c;
      const double own0 = camera.near_m / c.z();
      const double own1 = std::min(camera.far_m / c.z(), camera.max_range_m);
      double t0 = own0, t1 = own1;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(ray.d[a]) < 1e-12) {
          if (origin_[a] < volume.min[a] || origin_[a] > volume.max[a]) t1 = -1.0;
          continue;
        }
        const double ta = (volume.min[a] - origin_[a]) / ray.d[a];
        const double tb = (volume.max[a] - origin_[a]) / ray.d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      ray.t_enter = t0 <= t1 ? t0 : own0;
      ray.t_exit = t0 <= t1 ? t1 : own1;
    }
    // FCL robot shapes from the geometry at the home configuration (sizes only).
    robot::LinkPoses poses;
    std::vector<double> q0(static_cast<std::size_t>(robot.dof), 0.0);
    if (!robot::forward_kinematics(robot, q0, poses) ||
        !robot::world_geometry(robot, poses, geometry_)) {
      throw std::runtime_error("reference: robot geometry");
    }
    for (int i = 0; i < geometry_.count; ++i)
      fcl_robot_.push_back(fcl_shape(geometry_.primitives[static_cast<std::size_t>(i)]));
    request_.enable_nearest_points = true;
    request_.gjk_solver_type = fcl::GST_LIBCCD;
    request_.distance_tolerance = 1e-12;      // as the geometry oracle: FCL accurate to ~2e-8 m
    devnull_ = std::fopen("/dev/null", "w");  // qhull's complaints about flat sets
  }

  // Silhouette circle of the sphere (c, r) grown by the cover, as 3D points on the tangent cone
  // from the focal point (circumscribed polygon). False when the focal point is inside.
  bool add_sphere(const geo::Vec3& c, double r) {
    const geo::Vec3 v = c - origin_;
    const double d = v.norm();
    const double grown = r + cover_px_ * d / camera_.intrinsics.fx;
    if (d <= grown * 1.001) return false;
    const double rho =
        grown * d / std::sqrt(d * d - grown * grown) / std::cos(std::numbers::pi / kCirclePoints);
    const geo::Vec3 axis = v / d;
    const geo::Vec3 u = axis.unitOrthogonal();
    const geo::Vec3 w = axis.cross(u);
    for (int k = 0; k < kCirclePoints; ++k) {
      const double a = 2.0 * std::numbers::pi * k / kCirclePoints;
      const geo::Vec3 p = c + rho * (std::cos(a) * u + std::sin(a) * w);
      points3_.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
    }
    return true;
  }

  // B.a: every primitive's projected hull filled into robot_mask_ (all of it when a primitive
  // reaches behind the camera).
  void render_robot() {
    robot_mask_.setTo(0);
    for (int i = 0; i < geometry_.count; ++i) {
      const robot::WorldPrimitive& p = geometry_.primitives[static_cast<std::size_t>(i)];
      points3_.clear();
      bool ok = true;
      if (p.kind == robot::PrimitiveKind::kCapsule) {
        ok = add_sphere(p.capsule.a, p.capsule.radius) && add_sphere(p.capsule.b, p.capsule.radius);
      } else if (p.kind == robot::PrimitiveKind::kSphere) {
        ok = add_sphere(p.sphere.center, p.sphere.radius);
      } else {
        const double far = (p.box.pose.translation() - origin_).norm() + p.box.half_extents.norm();
        const geo::Vec3 h =
            p.box.half_extents + geo::Vec3::Constant(cover_px_ * far / camera_.intrinsics.fx);
        for (int k = 0; k < 8; ++k) {
          const geo::Vec3 corner =
              p.box.pose * geo::Vec3((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(),
                                     (k & 4) ? h.z() : -h.z());
          points3_.emplace_back(static_cast<float>(corner.x()), static_cast<float>(corner.y()),
                                static_cast<float>(corner.z()));
        }
      }
      for (const cv::Point3f& q : points3_) {
        const geo::Vec3 c = world_to_camera_ * geo::Vec3(q.x, q.y, q.z);
        ok = ok && c.z() > camera_.near_m;
      }
      if (!ok) {
        robot_mask_.setTo(255);
        return;
      }
      cv::projectPoints(points3_, rvec_, tvec_, k_, dist_, points2_);
      cv::convexHull(points2_, hull2_);
      polygon_.clear();
      for (const cv::Point2f& q : hull2_)
        polygon_.emplace_back(static_cast<int>(std::lround(q.x)),
                              static_cast<int>(std::lround(q.y)));
      cv::fillConvexPoly(robot_mask_, polygon_, 255);
    }
  }

  // qhull "Qt" of the 3D points; compact vertices and CCW-from-outside triangles into `hull`.
  bool run_qhull(std::vector<coordT>& pts, Hull& hull) {
    hull.vertices.clear();
    hull.faces.clear();
    const int count = static_cast<int>(pts.size() / 3);
    if (count < 4) return false;
    qhT qh_qh;
    qhT* qh = &qh_qh;  // the qhull macros name it qh
    qh_zero(qh, devnull_);
    char options[] = "qhull Qt";
    bool ok = qh_new_qhull(qh, 3, count, pts.data(), False, options, nullptr, devnull_) == 0;
    if (ok) {
      hull.remap.assign(static_cast<std::size_t>(count), -1);
      for (vertexT* v = qh->vertex_list; v != nullptr && v->next != nullptr; v = v->next) {
        const int id = qh_pointid(qh, v->point);
        hull.remap[static_cast<std::size_t>(id)] = static_cast<int>(hull.vertices.size());
        hull.vertices.emplace_back(v->point[0], v->point[1], v->point[2]);
      }
      for (facetT* f = qh->facet_list; ok && f != nullptr && f->next != nullptr; f = f->next) {
        if (qh_setsize(qh, f->vertices) != 3) {
          ok = false;
          break;
        }
        std::array<int, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          const int id = qh_pointid(qh, static_cast<vertexT*>(SETelem_(f->vertices, k))->point);
          tri[static_cast<std::size_t>(k)] = hull.remap[static_cast<std::size_t>(id)];
        }
        const auto at = [&](int j) -> const fcl::Vector3d& {
          return hull.vertices[static_cast<std::size_t>(j)];
        };
        const fcl::Vector3d normal(f->normal[0], f->normal[1], f->normal[2]);
        if ((at(tri[1]) - at(tri[0])).cross(at(tri[2]) - at(tri[0])).dot(normal) < 0.0)
          std::swap(tri[1], tri[2]);
        hull.faces.insert(hull.faces.end(), {3, tri[0], tri[1], tri[2]});
      }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    return ok;
  }

  cam::CameraModel camera_;
  robot::KinematicModel robot_;
  int w_ = 0, h_ = 0;
  std::size_t n_ = 0;
  double cover_px_ = 0.0;
  cv::Mat k_, dist_, rvec_, tvec_;
  geo::Vec3 origin_ = geo::Vec3::Zero();
  geo::Pose world_to_camera_ = geo::Pose::Identity();
  std::vector<Ray> rays_;
  // A.a
  cv::Mat thr_, lo_, hi_;  // depth
  cv::Mat bg_bgr_;         // colour
  double bg_mean_ = 1.0;
  cv::Mat fg_, above_, below_, valid_, bgr_, scaled_, diff_, closed_, kernel_;
  std::vector<cv::Mat> channels_;
  // B.a
  robot::RobotGeometry geometry_;
  cv::Mat robot_mask_, unknown_;
  std::vector<cv::Point3f> points3_;
  std::vector<cv::Point2f> points2_, hull2_;
  std::vector<cv::Point> polygon_;
  // A.b .. C.b
  cv::Mat labels_, stats_, centroids_;
  std::vector<std::vector<cv::Point>> pixel_lists_;
  std::vector<std::vector<coordT>> lifted_;
  std::vector<Hull> hulls_;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> fcl_robot_;
  std::vector<std::shared_ptr<fcl::Convexd>> convex_;
  fcl::DistanceRequestd request_;
  std::FILE* devnull_ = nullptr;
};

}  // namespace vigil::pipeline::test
