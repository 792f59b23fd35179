#include "contact/wrench.hpp"

namespace graspd {

void wrench(const double* points, const double* forces, int64_t n, const Vec3& center, double* out) {
  Vec3 F = Vec3::Zero(), T = Vec3::Zero();
  for (int64_t i = 0; i < n; ++i) {
    const Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    const Vec3 f(forces[3 * i], forces[3 * i + 1], forces[3 * i + 2]);
    F += f;
    T += (x - center).cross(f);
  }
  for (int k = 0; k < 3; ++k) {
    out[k] = F[k];
    out[3 + k] = T[k];
  }
}

void adj_wrench(const double* points, const double* forces, int64_t n, const Vec3& center, double* adj_points,
                double* adj_forces, const double* adj_wrench) {
  const Vec3 aF(adj_wrench[0], adj_wrench[1], adj_wrench[2]), aT(adj_wrench[3], adj_wrench[4], adj_wrench[5]);
  for (int64_t i = 0; i < n; ++i) {
    const Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    const Vec3 f(forces[3 * i], forces[3 * i + 1], forces[3 * i + 2]);
    // d/df of (x - c) x f . aT is aT x (x - c); d/dx is f x aT.
    const Vec3 gf = aF + aT.cross(x - center), gx = f.cross(aT);
    for (int k = 0; k < 3; ++k) {
      if (adj_forces) adj_forces[3 * i + k] += gf[k];
      if (adj_points) adj_points[3 * i + k] += gx[k];
    }
  }
}

}  // namespace graspd
