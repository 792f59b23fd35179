#include "mesh/sample_surface.hpp"

#include <algorithm>
#include <cmath>

namespace graspd {

SurfaceSampler::SurfaceSampler(std::vector<SurfaceTriangle> triangles) {
  std::vector<double> area;
  for (const SurfaceTriangle& t : triangles) {
    const double a = 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    if (!(a > 0)) continue;
    tris_.push_back(t);
    area.push_back(a);
    total_ += a;
  }
  cdf_.resize(tris_.size());
  double acc = 0;
  for (size_t i = 0; i < tris_.size(); ++i) cdf_[i] = (acc += area[i] / total_);
}

SurfaceSampler SurfaceSampler::of_mesh(const TriMesh& m) {
  std::vector<SurfaceTriangle> tris(m.faces.size());
  const auto& V = m.vertices;
  for (size_t f = 0; f < m.faces.size(); ++f)
    tris[f] = {V[m.faces[f][0]], V[m.faces[f][1]], V[m.faces[f][2]], int64_t(f)};
  return SurfaceSampler(std::move(tris));
}

size_t SurfaceSampler::triangle_at(double u) const {
  const size_t t = size_t(std::lower_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin());
  return t < tris_.size() ? t : tris_.size() - 1;  // u past a last fraction rounded below 1
}

SurfacePoint SurfaceSampler::point_on(size_t t, Rng& rng) const {
  double r1 = rng.uniform(), r2 = rng.uniform();
  if (r1 + r2 > 1) {
    r1 = 1 - r1;
    r2 = 1 - r2;
  }
  const SurfaceTriangle& T = tris_[t];
  SurfacePoint p;
  p.position = T.a + r1 * (T.b - T.a) + r2 * (T.c - T.a);
  p.normal = (T.b - T.a).cross(T.c - T.a).normalized();
  p.source = T.source;
  return p;
}

std::vector<int64_t> farthest_point_selection(const std::vector<Vec3>& points, int64_t k) {
  const int64_t m = int64_t(points.size());
  std::vector<int64_t> chosen;
  if (k >= m) {  // nothing to select from
    for (int64_t i = 0; i < m; ++i) chosen.push_back(i);
    return chosen;
  }
  if (k <= 0) return chosen;
  chosen.reserve(size_t(k));
  std::vector<double> dmin(size_t(m), INFINITY);  // squared distance to the chosen set
  int64_t cur = 0;
  for (int64_t s = 0; s < k; ++s) {
    chosen.push_back(cur);
    int64_t best = 0;
    double bestd = -1;
    for (int64_t i = 0; i < m; ++i) {
      const double d = (points[size_t(i)] - points[size_t(cur)]).squaredNorm();
      if (d < dmin[size_t(i)]) dmin[size_t(i)] = d;
      if (dmin[size_t(i)] > bestd) {
        bestd = dmin[size_t(i)];
        best = i;
      }
    }
    cur = best;
  }
  return chosen;
}

}  // namespace graspd
