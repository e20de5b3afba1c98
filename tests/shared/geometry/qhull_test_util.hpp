#pragma once
// Shared by the geometry oracles and benchmarks (host only: links qhull): qhull runs on point
// sets through the reentrant C API (libqhullcpp's headers do not compile as C++20).
#include <libqhull_r/qhull_ra.h>

#include <array>
#include <cstddef>
#include <cstdio>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "shared/geometry/types.hpp"

namespace vigil::geo::testutil {

// One qhull run (reentrant C API), freed on scope exit.
struct QhullRun {
  qhT qh;
  QhullRun() { qh_zero(&qh, stderr); }
  ~QhullRun() {
    qh_freeqhull(&qh, !qh_ALL);
    int curlong = 0;
    int totlong = 0;
    qh_memfreeshort(&qh, &curlong, &totlong);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
};

inline std::vector<coordT> qhull_coords(std::span<const Vec3> points) {
  std::vector<coordT> coords;
  for (const Vec3& p : points)
    coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  return coords;
}

// What qhull says about a point set's hull.
struct QhullHull {
  bool ok = false;
  std::vector<int> vertex_ids;     // input indices, in qhull's vertex order
  std::vector<Plane> planes;       // facets (coplanar ones merged by qhull's default 'C-0')
  std::vector<double> facet_area;  // per plane
  double volume = 0.0;             // area in 2D
};

// Hull of the dim-dimensional points in `coords` (dim 2 or 3; a 2D normal has z = 0).
inline QhullHull qhull_hull(std::span<const double> coords, int dim, const char* options) {
  QhullHull h;
  std::vector<coordT> pts(coords.begin(), coords.end());
  std::vector<char> flags(options, options + std::char_traits<char>::length(options) + 1);
  QhullRun run;
  if (qh_new_qhull(&run.qh, dim, static_cast<int>(pts.size()) / dim, pts.data(), False,
                   flags.data(), nullptr, stderr) != 0) {
    return h;
  }
  qhT* qh = &run.qh;  // the FORALL macros name it qh
  qh_getarea(qh, qh->facet_list);
  h.volume = qh->totvol;
  vertexT* vertex = nullptr;
  facetT* facet = nullptr;
  FORALLvertices h.vertex_ids.push_back(qh_pointid(qh, vertex->point));
  FORALLfacets {
    Plane p;
    p.normal = Vec3::Zero();
    for (int k = 0; k < dim; ++k)
      p.normal[k] = facet->normal[k];
    p.offset = -facet->offset;  // qhull: n . x + offset <= 0 inside
    h.planes.push_back(p);
    h.facet_area.push_back(facet->f.area);
  }
  h.ok = true;
  return h;
}

// qhull 'Qt' (triangulated facets) of 3D points, with each triangle's vertices ordered
// counter-clockwise seen from outside (as FCL's Convex wants them).
struct TriangulatedHull {
  bool ok = false;                            // qhull succeeded and every facet is a triangle
  std::vector<int> vertex_ids;                // input indices, in qhull's vertex order
  std::vector<std::array<int, 3>> triangles;  // input indices
  std::vector<Plane> planes;                  // per triangle
};

inline TriangulatedHull qhull_triangulated(std::span<const Vec3> points) {
  TriangulatedHull h;
  std::vector<coordT> coords = qhull_coords(points);
  QhullRun run;
  char options[] = "qhull Qt";
  if (qh_new_qhull(&run.qh, 3, static_cast<int>(points.size()), coords.data(), False, options,
                   nullptr, stderr) != 0) {
    return h;
  }
  qhT* qh = &run.qh;
  for (vertexT* v = qh->vertex_list; v != nullptr && v->next != nullptr; v = v->next)
    h.vertex_ids.push_back(qh_pointid(qh, v->point));
  for (facetT* f = qh->facet_list; f != nullptr && f->next != nullptr; f = f->next) {
    if (qh_setsize(qh, f->vertices) != 3) return h;
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      tri[static_cast<std::size_t>(k)] =
          qh_pointid(qh, static_cast<vertexT*>(SETelem_(f->vertices, k))->point);
    }
    const Vec3 normal(f->normal[0], f->normal[1], f->normal[2]);
    const auto at = [&points](int i) -> const Vec3& { return points[static_cast<std::size_t>(i)]; };
    if ((at(tri[1]) - at(tri[0])).cross(at(tri[2]) - at(tri[0])).dot(normal) < 0.0)
      std::swap(tri[1], tri[2]);
    h.triangles.push_back(tri);
    h.planes.push_back({normal, -f->offset});  // qhull: n . x + offset <= 0 inside
  }
  h.ok = true;
  return h;
}

}  // namespace vigil::geo::testutil
