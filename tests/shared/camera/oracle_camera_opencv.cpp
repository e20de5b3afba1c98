// Camera model against OpenCV (independent oracle): cv::projectPoints for projection with pose
// and distortion, cv::undistortPoints for the inverse, on random cameras and points.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "shared/camera/camera_model.hpp"

namespace vigil::cam {
namespace {

using geo::Vec2;
using geo::Vec3;

// A random camera: size, focal lengths (fx != fy), principal point off centre, pose, and
// distortion of real-lens magnitude for its field of view (one-to-one across the image, which
// both models need: OpenCV's fixed-point undistortion diverges otherwise).
CameraModel random_camera(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> size_pick(0, 2);
  const int sizes[3][2] = {{160, 120}, {640, 480}, {1280, 960}};
  const int s = size_pick(rng);
  CameraModel m;
  Intrinsics& k = m.intrinsics;
  k.width = sizes[s][0];
  k.height = sizes[s][1];
  // Horizontal aperture between 35 and 80 degrees.
  const double half = (0.5 * (57.5 + 22.5 * u(rng))) * std::acos(-1.0) / 180.0;
  k.fx = 0.5 * k.width / std::tan(half);
  k.fy = k.fx * (1.0 + 0.03 * u(rng));
  k.cx = 0.5 * (k.width - 1) + 0.03 * k.width * u(rng);
  k.cy = 0.5 * (k.height - 1) + 0.03 * k.height * u(rng);
  // Scaled by the corner's normalised radius r_c: radial terms at the corner up to 10%, 3% and
  // 0.5% (k1 r_c^2, k2 r_c^4, k3 r_c^6), as real lenses of that field of view have.
  const double rc2 = std::pow(std::max(k.cx + 0.5, k.width - 0.5 - k.cx) / k.fx, 2) +
                     std::pow(std::max(k.cy + 0.5, k.height - 0.5 - k.cy) / k.fy, 2);
  k.k1 = 0.10 * u(rng) / rc2;
  k.k2 = 0.03 * u(rng) / (rc2 * rc2);
  k.p1 = 0.002 * u(rng);
  k.p2 = 0.002 * u(rng);
  k.k3 = 0.005 * u(rng) / (rc2 * rc2 * rc2);
  const Vec3 pos(3.0 * u(rng), 3.0 * u(rng), 1.0 + 2.0 * u(rng));
  const Vec3 target(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
  m.camera_to_world = look_at(pos, target);
  // Roll about the optical axis, so that the pose is not only look_at's upright ones.
  m.camera_to_world.rotate(Eigen::AngleAxisd(0.5 * u(rng), Vec3::UnitZ()));
  return m;
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

cv::Mat camera_matrix(const Intrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}
cv::Mat dist_coeffs(const Intrinsics& k) {
  return (cv::Mat_<double>(1, 5) << k.k1, k.k2, k.p1, k.p2, k.k3);
}

// OpenCV's projection of world points, with rvec/tvec of the world-to-camera transform.
std::vector<cv::Point2d> cv_project(const CameraModel& m, const std::vector<cv::Point3d>& pts) {
  const geo::Pose w2c = m.camera_to_world.inverse();
  cv::Mat r(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      r.at<double>(i, j) = w2c.linear()(i, j);
  }
  cv::Mat rvec;
  cv::Rodrigues(r, rvec);
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << w2c.translation().x(), w2c.translation().y(),
                        w2c.translation().z());
  std::vector<cv::Point2d> out;
  cv::projectPoints(pts, rvec, tvec, camera_matrix(m.intrinsics), dist_coeffs(m.intrinsics), out);
  return out;
}

TEST(CameraOracle, ProjectionMatchesProjectPoints) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(0.2, 12.0);
  double worst = 0;
  for (int c = 0; c < 100; ++c) {
    const CameraModel m = random_camera(rng);
    // Points inside a pyramid 10% wider than the image, at random depths.
    const double tx =
        1.1 * std::max(m.intrinsics.cx, m.intrinsics.width - m.intrinsics.cx) / m.intrinsics.fx;
    const double ty =
        1.1 * std::max(m.intrinsics.cy, m.intrinsics.height - m.intrinsics.cy) / m.intrinsics.fy;
    std::vector<cv::Point3d> pts;
    std::vector<Vec3> world;
    for (int i = 0; i < 200; ++i) {
      const double z = depth(rng);
      const Vec3 w = m.camera_to_world * Vec3(tx * z * u(rng), ty * z * u(rng), z);
      world.push_back(w);
      pts.emplace_back(w.x(), w.y(), w.z());
    }
    const std::vector<cv::Point2d> ref = cv_project(m, pts);
    for (std::size_t i = 0; i < world.size(); ++i) {
      const auto px = m.project(world[i]);
      ASSERT_TRUE(px.has_value()) << "camera " << c << " point " << i;
      const double err = std::hypot(px->x() - ref[i].x, px->y() - ref[i].y);
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-8) << "camera " << c << " point " << i;
    }
  }
  RecordProperty("worst_projection_error_px", sci(worst));
}

TEST(CameraOracle, UndistortionMatchesUndistortPoints) {
  std::mt19937_64 rng(22);
  double worst_cv = 0, worst_round_trip = 0;
  for (int c = 0; c < 100; ++c) {
    const CameraModel m = random_camera(rng);
    const Intrinsics& k = m.intrinsics;
    std::uniform_real_distribution<double> pu(-0.5, k.width - 0.5), pv(-0.5, k.height - 0.5);
    std::vector<cv::Point2d> pixels;
    for (int i = 0; i < 200; ++i)
      pixels.emplace_back(pu(rng), pv(rng));
    // OpenCV iterates x = (x_d - delta(x)) / radial(x): a contraction for these lenses; 200
    // iterations bring it to round-off.
    std::vector<cv::Point2d> normalised;
    cv::undistortPoints(pixels, normalised, camera_matrix(k), dist_coeffs(k), cv::noArray(),
                        cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT, 200, 0.0));
    std::vector<cv::Point3d> back;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Vec3 ray = m.ray_camera(Vec2(pixels[i].x, pixels[i].y));
      // Compare in pixels: normalised difference times the focal length.
      const double err =
          std::hypot(k.fx * (ray.x() - normalised[i].x), k.fy * (ray.y() - normalised[i].y));
      worst_cv = std::max(worst_cv, err);
      ASSERT_LT(err, 1e-6) << "camera " << c << " pixel " << pixels[i];
      const Vec3 w = m.back_project(Vec2(pixels[i].x, pixels[i].y), 2.5);
      back.emplace_back(w.x(), w.y(), w.z());
    }
    // Our back-projection re-projected by OpenCV lands on the pixel it came from.
    const std::vector<cv::Point2d> re = cv_project(m, back);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const double err = std::hypot(re[i].x - pixels[i].x, re[i].y - pixels[i].y);
      worst_round_trip = std::max(worst_round_trip, err);
      ASSERT_LT(err, 1e-9) << "camera " << c << " pixel " << pixels[i];
    }
  }
  RecordProperty("worst_undistort_vs_opencv_px", sci(worst_cv));
  RecordProperty("worst_round_trip_px", sci(worst_round_trip));
}

TEST(CameraOracle, ViewVolumeProjectsInsideTheImage) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int c = 0; c < 50; ++c) {
    CameraModel m = random_camera(rng);
    m.near_m = 0.1;
    m.far_m = 8.0;
    geo::FixedPolytope<8, 6> f;
    m.view_volume(f);
    ASSERT_EQ(f.vertices().size(), 8u) << "camera " << c;
    std::vector<cv::Point3d> pts;
    for (const Vec3& v : f.vertices())
      pts.emplace_back(v.x(), v.y(), v.z());
    for (int i = 0; i < 500; ++i) {
      Vec3 p = Vec3::Zero();
      double sum = 0;
      for (const Vec3& v : f.vertices()) {
        const double w = std::pow(unit(rng), 4.0);
        p += w * v;
        sum += w;
      }
      p /= sum;
      pts.emplace_back(p.x(), p.y(), p.z());
    }
    const std::vector<cv::Point2d> px = cv_project(m, pts);
    for (const cv::Point2d& q : px) {
      ASSERT_GE(q.x, -0.5);
      ASSERT_LE(q.x, m.intrinsics.width - 0.5);
      ASSERT_GE(q.y, -0.5);
      ASSERT_LE(q.y, m.intrinsics.height - 0.5);
    }
  }
}

TEST(CameraOracle, FoldedPointsThatOpenCvPutsInTheImageAreRejected) {
  // Barrel distortion k1 = -0.3 on the PMD camera: OpenCV's formula maps a point 59.5 deg off
  // axis (far outside the 40 deg field of view) into the image; project() must not.
  CameraModel m = pmd_vision_19k(geo::Pose::Identity());
  m.intrinsics.k1 = -0.3;
  const std::vector<cv::Point3d> pts{{1.7, 0.0, 1.0}};
  const std::vector<cv::Point2d> ref = cv_project(m, pts);
  EXPECT_GT(ref[0].x, 0.0);
  EXPECT_LT(ref[0].x, m.intrinsics.width - 1.0);
  EXPECT_FALSE(m.project(Vec3(1.7, 0.0, 1.0)).has_value());
}

}  // namespace
}  // namespace vigil::cam
