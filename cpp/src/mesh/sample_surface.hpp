// Sampling of triangle surfaces: points uniform by area (one table of cumulative area
// fractions, one barycentric draw) and greedy farthest-point selection. The hand's
// contact points and the synthesis' initial surface points both come from here.
#pragma once
#include <cstdint>
#include <vector>

#include "common/math.hpp"
#include "common/rng.hpp"
#include "mesh/mesh.hpp"

namespace graspd {

struct SurfaceTriangle {
  Vec3 a, b, c;        // corners [m], counter-clockwise seen from outside
  int64_t source = 0;  // the caller's tag (a face index, a link index, ...)
};

struct SurfacePoint {
  Vec3 position;       // [m] on the triangle
  Vec3 normal;         // unit normal of the triangle ((b - a) x (c - a), normalised)
  int64_t source = 0;  // the triangle's tag
};

// Triangles with positive area and the running sum of their area fractions: triangle t
// is picked for u in (cdf[t - 1], cdf[t]], so with probability area(t) / total.
class SurfaceSampler {
 public:
  SurfaceSampler() = default;
  // Keeps the triangles whose area is > 0 (drops degenerate and non-finite ones), in order.
  explicit SurfaceSampler(std::vector<SurfaceTriangle> triangles);
  // Every face of m, tagged with its face index.
  static SurfaceSampler of_mesh(const TriMesh& m);

  bool empty() const { return tris_.empty(); }
  double total_area() const { return total_; }  // [m^2] of the kept triangles
  const std::vector<SurfaceTriangle>& triangles() const { return tris_; }

  // The kept triangle at area fraction u in [0, 1): the first t with cdf[t] >= u.
  size_t triangle_at(double u) const;
  // A point uniform on triangle t by area: two draws r1, r2 from rng, folded into the
  // triangle when r1 + r2 > 1; position a + r1 (b - a) + r2 (c - a).
  SurfacePoint point_on(size_t t, Rng& rng) const;
  // triangle_at(u) then point_on(...): u picks the triangle, rng the point on it.
  SurfacePoint sample(double u, Rng& rng) const { return point_on(triangle_at(u), rng); }

 private:
  std::vector<SurfaceTriangle> tris_;  // (nt) kept triangles
  std::vector<double> cdf_;            // (nt) running sum of area / total, non-decreasing
  double total_ = 0;
};

// Greedy farthest-point selection of k of the points (k >= number of points: all of them,
// in order). Starts at point 0; each next one is the point whose squared distance to the
// chosen set is largest (ties: the lowest index). Returns the indices in the order chosen.
// Costs k x n distance evaluations.
std::vector<int64_t> farthest_point_selection(const std::vector<Vec3>& points, int64_t k);

}  // namespace graspd
