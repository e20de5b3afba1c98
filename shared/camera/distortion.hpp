#pragma once
// OpenCV's lens distortion model (k1, k2, p1, p2, k3) on normalised image coordinates
// (x/z, y/z in the camera frame), and its inverse. Allocation-free and deterministic.
#include <Eigen/Core>

#include "shared/camera/camera_model.hpp"

namespace vigil::cam {

using Mat2 = Eigen::Matrix2d;

// True when the intrinsics describe a usable camera: positive size and focal lengths, all
// coefficients finite.
bool valid(const Intrinsics& k);

// Undistorted normalised point -> distorted normalised point, exactly as cv::projectPoints:
//   r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3
//   xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2),  yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y
// If jacobian is not null it receives d(xd, yd)/d(x, y).
Eigen::Vector2d distort(const Intrinsics& k, const Eigen::Vector2d& n, Mat2* jacobian = nullptr);

// Distorted normalised point -> undistorted normalised point: Newton's method on distort() with
// a backtracking step, at most kUndistortIterations iterations (deterministic; converges
// quadratically, to ~1e-15 for any calibration of a real lens inside its field of view).
inline constexpr int kUndistortIterations = 30;
Eigen::Vector2d undistort(const Intrinsics& k, const Eigen::Vector2d& d);

// The radial part of the model, r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6), folds back beyond the
// first zero of its derivative 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6 (e.g. barrel distortion with
// k1 < 0): points far outside the field of view would then land inside the image. True when the
// derivative is positive on the whole interval [0, r2] (r2 = squared normalised radius), i.e. the
// model is one-to-one up to that radius. Closed form, O(1).
bool radially_monotonic(const Intrinsics& k, double r2);

}  // namespace vigil::cam
