#include "mesh/mass_properties.hpp"

#include <cmath>

#include "common/error.hpp"

namespace graspd {

MassProperties mass_properties(const TriMesh& m, double density) {
  validate_mesh(m, "object mesh");
  if (!(density > 0) || !std::isfinite(density))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "density must be positive and finite, got ", density);
  // Integrals of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over the solid.
  double intg[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  auto sub = [](double w0, double w1, double w2, double& f1, double& f2, double& f3, double& g0, double& g1,
                double& g2) {
    const double t0 = w0 + w1;
    f1 = t0 + w2;
    const double t1 = w0 * w0, t2 = t1 + w1 * t0;
    f2 = t2 + w2 * f1;
    f3 = w0 * t1 + w1 * t2 + w2 * f2;
    g0 = f2 + w0 * (f1 + w0);
    g1 = f2 + w1 * (f1 + w1);
    g2 = f2 + w2 * (f1 + w2);
  };
  for (const auto& f : m.faces) {
    const Vec3 &p0 = m.vertices[f[0]], &p1 = m.vertices[f[1]], &p2 = m.vertices[f[2]];
    const Vec3 d = (p1 - p0).cross(p2 - p0);
    double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z, g2z;
    sub(p0.x(), p1.x(), p2.x(), f1x, f2x, f3x, g0x, g1x, g2x);
    sub(p0.y(), p1.y(), p2.y(), f1y, f2y, f3y, g0y, g1y, g2y);
    sub(p0.z(), p1.z(), p2.z(), f1z, f2z, f3z, g0z, g1z, g2z);
    intg[0] += d.x() * f1x;
    intg[1] += d.x() * f2x;
    intg[2] += d.y() * f2y;
    intg[3] += d.z() * f2z;
    intg[4] += d.x() * f3x;
    intg[5] += d.y() * f3y;
    intg[6] += d.z() * f3z;
    intg[7] += d.x() * (p0.y() * g0x + p1.y() * g1x + p2.y() * g2x);
    intg[8] += d.y() * (p0.z() * g0y + p1.z() * g1y + p2.z() * g2y);
    intg[9] += d.z() * (p0.x() * g0z + p1.x() * g1z + p2.x() * g2z);
  }
  const double mult[10] = {1.0 / 6, 1.0 / 24, 1.0 / 24, 1.0 / 24, 1.0 / 60, 1.0 / 60, 1.0 / 60, 1.0 / 120, 1.0 / 120, 1.0 / 120};
  for (int i = 0; i < 10; ++i) intg[i] *= mult[i];
  MassProperties mp;
  mp.volume = intg[0];
  const double extent = [&] {
    Vec3 lo, hi;
    m.bounds(lo, hi);
    return (hi - lo).maxCoeff();
  }();
  if (!(mp.volume > 1e-9 * extent * extent * extent))
    fail(GRASPD_ERR_INVALID_MESH, "object mesh encloses no positive volume (", mp.volume,
         " m^3): it must be closed and wound outward to give mass properties");
  mp.mass = density * mp.volume;
  mp.com = Vec3(intg[1], intg[2], intg[3]) / mp.volume;
  const Vec3& c = mp.com;
  // Inertia about the origin, then moved to the centre of mass (parallel axis theorem).
  Mat3 I;
  I(0, 0) = intg[5] + intg[6];
  I(1, 1) = intg[4] + intg[6];
  I(2, 2) = intg[4] + intg[5];
  I(0, 1) = I(1, 0) = -intg[7];
  I(1, 2) = I(2, 1) = -intg[8];
  I(0, 2) = I(2, 0) = -intg[9];
  I *= density;
  mp.inertia = I - mp.mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
  return mp;
}

ObjectDynamics object_dynamics(const TriMesh& m, const Vec3& lo, const Vec3& hi, double mass) {
  if (!(mass > 0) || !std::isfinite(mass)) fail(GRASPD_ERR_INVALID_ARGUMENT, "mass must be > 0, got ", mass);
  bool box = m.faces.empty();
  MassProperties mp{};
  if (!box) {
    try {
      mp = mass_properties(m, 1000.0);
      box = !(mp.mass > 0);
    } catch (const Error& e) {
      if (e.status() != GRASPD_ERR_INVALID_MESH) throw;
      box = true;  // open or inconsistently wound: no volume to integrate
    }
  }
  ObjectDynamics d;
  d.mass = mass;
  d.used_box = box;
  if (!box) {
    d.com = mp.com;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d.inertia(i, j) = mp.inertia(i, j) * (mass / mp.mass);
  } else {
    double e[3];
    for (int k = 0; k < 3; ++k) {
      d.com[k] = 0.5 * (lo[k] + hi[k]);
      e[k] = hi[k] - lo[k];
    }
    d.inertia(0, 0) = mass / 12 * (e[1] * e[1] + e[2] * e[2]);
    d.inertia(1, 1) = mass / 12 * (e[0] * e[0] + e[2] * e[2]);
    d.inertia(2, 2) = mass / 12 * (e[0] * e[0] + e[1] * e[1]);
  }
  d.length = std::sqrt((d.inertia(0, 0) + d.inertia(1, 1) + d.inertia(2, 2)) / (2 * mass));
  return d;
}

}  // namespace graspd
