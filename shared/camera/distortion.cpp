#include "shared/camera/distortion.hpp"

#include <cmath>

namespace vigil::cam {

bool valid(const Intrinsics& k) {
  const auto finite = [](double v) { return std::isfinite(v); };
  return k.width > 0 && k.height > 0 && finite(k.fx) && finite(k.fy) && k.fx > 0 && k.fy > 0 &&
         finite(k.cx) && finite(k.cy) && finite(k.k1) && finite(k.k2) && finite(k.p1) &&
         finite(k.p2) && finite(k.k3);
}

Eigen::Vector2d distort(const Intrinsics& k, const Eigen::Vector2d& n, Mat2* jacobian) {
  const double x = n.x(), y = n.y();
  const double s = x * x + y * y;
  const double radial = 1.0 + s * (k.k1 + s * (k.k2 + s * k.k3));
  const Eigen::Vector2d d(x * radial + 2.0 * k.p1 * x * y + k.p2 * (s + 2.0 * x * x),
                          y * radial + k.p1 * (s + 2.0 * y * y) + 2.0 * k.p2 * x * y);
  if (jacobian != nullptr) {
    const double dradial = k.k1 + s * (2.0 * k.k2 + s * 3.0 * k.k3);  // d radial / d s
    const double cross = 2.0 * x * y * dradial;
    (*jacobian)(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * k.p1 * y + 6.0 * k.p2 * x;
    (*jacobian)(0, 1) = cross + 2.0 * k.p1 * x + 2.0 * k.p2 * y;
    (*jacobian)(1, 0) = cross + 2.0 * k.p1 * x + 2.0 * k.p2 * y;
    (*jacobian)(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * k.p1 * y + 2.0 * k.p2 * x;
  }
  return d;
}

Eigen::Vector2d undistort(const Intrinsics& k, const Eigen::Vector2d& d) {
  // The distorted point is the usual first guess (OpenCV starts there too); Newton then needs
  // 3-6 iterations for real lenses. Stop at round-off level of the target.
  const double tol = 4e-16 * (1.0 + d.norm());
  const double tol2 = tol * tol;
  Eigen::Vector2d n = d;
  Mat2 jac;
  Eigen::Vector2d f = distort(k, n, &jac) - d;
  double err2 = f.squaredNorm();
  for (int it = 0; it < kUndistortIterations && err2 > tol2; ++it) {
    const double det = jac.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-300) break;
    const Eigen::Vector2d step((jac(1, 1) * f.x() - jac(0, 1) * f.y()) / det,
                               (-jac(1, 0) * f.x() + jac(0, 0) * f.y()) / det);
    // Backtracking keeps the residual decreasing where the model bends (strong distortion);
    // with a full step accepted this is plain Newton.
    bool improved = false;
    double t = 1.0;
    for (int ls = 0; ls < 12 && !improved; ++ls, t *= 0.5) {
      const Eigen::Vector2d cand = n - t * step;
      Mat2 jac_c;
      const Eigen::Vector2d f_c = distort(k, cand, &jac_c) - d;
      const double e2 = f_c.squaredNorm();
      if (e2 < err2) {
        n = cand;
        f = f_c;
        jac = jac_c;
        err2 = e2;
        improved = true;
      }
    }
    if (!improved) break;  // at the round-off floor (or no descent): n is the best found
  }
  return n;
}

bool radially_monotonic(const Intrinsics& k, double r2) {
  if (!(r2 >= 0.0)) return false;  // also rejects NaN
  // g(t) = 1 + 3 k1 t + 5 k2 t^2 + 7 k3 t^3 with t = r^2 is d/dr of r * radial(r). g(0) = 1, so
  // g > 0 on [0, r2] iff g > 0 at r2 and at every critical point of g inside (0, r2).
  if (k.k1 >= 0.0 && k.k2 >= 0.0 && k.k3 >= 0.0) return true;  // g is non-decreasing
  if (!std::isfinite(r2)) return false;
  const auto g = [&k](double t) {
    return 1.0 + t * (3.0 * k.k1 + t * (5.0 * k.k2 + t * 7.0 * k.k3));
  };
  if (!(g(r2) > 0.0)) return false;
  // g'(t) = 3 k1 + 10 k2 t + 21 k3 t^2.
  const double a = 21.0 * k.k3, b = 10.0 * k.k2, c = 3.0 * k.k1;
  double roots[2];
  int n = 0;
  if (a == 0.0) {
    if (b != 0.0) roots[n++] = -c / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      // Numerically stable pair (no cancellation between b and the square root).
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      if (q != 0.0) {
        roots[n++] = q / a;
        roots[n++] = c / q;
      } else {
        roots[n++] = 0.0;
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    if (roots[i] > 0.0 && roots[i] < r2 && !(g(roots[i]) > 0.0)) return false;
  }
  return true;
}

}  // namespace vigil::cam
