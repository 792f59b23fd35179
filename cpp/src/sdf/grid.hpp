// Object signed distance grid: storage, query (forward + adjoint), build, save/load.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/large_pages.hpp"
#include "common/math.hpp"
#include "mesh/mesh.hpp"

namespace graspd {

struct SdfGrid {
  int64_t dims[3] = {0, 0, 0};  // nodes along x, y, z (each >= 2)
  Vec3 origin = Vec3::Zero();   // position of node (0, 0, 0) [m]
  double h = 0;                 // node spacing [m]
  std::vector<float, LargePageAllocator<float>> values;  // (dims[2] x dims[1] x dims[0]) signed distance [m], x fastest
  Vec3 bbox_min = Vec3::Zero(), bbox_max = Vec3::Zero();  // source mesh bounds [m]
  int64_t num_vertices = 0, num_faces = 0;
  double unreliable_line_fraction = 0;

  int64_t index(int64_t i, int64_t j, int64_t k) const { return (k * dims[1] + j) * dims[0] + i; }
  Vec3 node(int64_t i, int64_t j, int64_t k) const { return origin + h * Vec3(double(i), double(j), double(k)); }
};

// Build from a mesh (see docs/sdf.md for the method and its error bound).
SdfGrid build_sdf(const TriMesh& mesh, int64_t resolution, double padding);

// Grid files (docs/sdf.md#file-format): the grid, the mesh it was built from (may be empty) and
// a CRC-32C of both. load_sdf refuses (GRASPD_ERR_PARSE, naming the file) a file that is
// truncated, fails its checksum or has another version; mesh (may be null) receives the mesh.
constexpr uint32_t kGridFileVersion = 2;
void save_sdf(const SdfGrid& g, const TriMesh& mesh, const std::string& path);
SdfGrid load_sdf(const std::string& path, TriMesh* mesh = nullptr);

// One evaluation of the grid at a point: value, gradient, and what the Hessian
// needs, so callers pay for second derivatives only where they use them.
struct SdfSample {
  double phi;       // phi(x) (without offset) [m]
  Vec3 grad;        // d phi / dx
  // for sdf_hessian:
  double txy, txz, tyz;  // mixed second derivatives of the cell interpolant [1/m]
  bool in[3];            // x inside the grid along each axis
  Vec3 e;                // x - clamp(x)
  double dist;           // |e|
};

// Inside the grid: trilinear interpolation; outside: phi(clamp(x)) + |x - clamp(x)|.
// With kHessian = false the second-derivative fields are left unset (hot loops that
// need only phi and grad); phi and grad are bitwise the same either way.
template <bool kHessian = true>
inline SdfSample sdf_sample(const SdfGrid& g, const Vec3& x) {
  SdfSample s;
  double t[3];
  int64_t c[3];
  double dist2 = 0;
  const double inv_h = 1.0 / g.h;
  for (int k = 0; k < 3; ++k) {
    const double u = (x[k] - g.origin[k]) * inv_h;
    const double umax = double(g.dims[k] - 1);
    const double uc = !(u > 0) ? 0.0 : (u > umax ? umax : u);  // a NaN (and -0) clamps to +0
    s.in[k] = (u >= 0 && u <= umax);
    s.e[k] = s.in[k] ? 0.0 : x[k] - (g.origin[k] + uc * g.h);  // exactly 0 inside
    dist2 += s.e[k] * s.e[k];
    int64_t ci = static_cast<int64_t>(uc);
    if (ci > g.dims[k] - 2) ci = g.dims[k] - 2;
    c[k] = ci;
    t[k] = uc - double(ci);
  }
  const int64_t sx = 1, sy = g.dims[0], sz = g.dims[0] * g.dims[1];
  const float* v = g.values.data() + g.index(c[0], c[1], c[2]);
  const double c000 = v[0], c100 = v[sx], c010 = v[sy], c110 = v[sx + sy];
  const double c001 = v[sz], c101 = v[sx + sz], c011 = v[sy + sz], c111 = v[sx + sy + sz];
  const double tx = t[0], ty = t[1], tz = t[2];
  // Interpolate along x, then y, then z.
  const double c00 = c000 + tx * (c100 - c000), c10 = c010 + tx * (c110 - c010);
  const double c01 = c001 + tx * (c101 - c001), c11 = c011 + tx * (c111 - c011);
  const double c0 = c00 + ty * (c10 - c00), c1 = c01 + ty * (c11 - c01);
  const double T = c0 + tz * (c1 - c0);
  // Partial derivatives with respect to t (cell units).
  const double ax0 = c100 - c000, ax1 = c110 - c010, ax2 = c101 - c001, ax3 = c111 - c011;
  const double dx0 = ax0 + ty * (ax1 - ax0), dx1 = ax2 + ty * (ax3 - ax2);
  const double Tx = dx0 + tz * (dx1 - dx0);
  const double Ty = (c10 - c00) + tz * ((c11 - c01) - (c10 - c00));
  const double Tz = c1 - c0;
  s.grad = Vec3(s.in[0] ? Tx * inv_h : 0, s.in[1] ? Ty * inv_h : 0, s.in[2] ? Tz * inv_h : 0);
  s.phi = T;
  s.dist = std::sqrt(dist2);
  if (s.dist > 0) {
    s.phi += s.dist;
    s.grad += s.e * (1.0 / s.dist);
  }
  if constexpr (kHessian) {
    const double inv_h2 = inv_h * inv_h;
    s.txy = ((ax1 - ax0) + tz * ((ax3 - ax2) - (ax1 - ax0))) * inv_h2;
    s.txz = (dx1 - dx0) * inv_h2;
    s.tyz = ((c11 - c01) - (c10 - c00)) * inv_h2;
  }
  return s;
}

// Hessian of phi at the sample: mixed terms of the cell interpolant on in-range axes,
// plus (I - e e^T / |e|^2) / |e| on the clamped ones.
inline Mat3 sdf_hessian(const SdfSample& s) {
  Mat3 H = Mat3::Zero();
  if (s.in[0] && s.in[1]) H(0, 1) = H(1, 0) = s.txy;
  if (s.in[0] && s.in[2]) H(0, 2) = H(2, 0) = s.txz;
  if (s.in[1] && s.in[2]) H(1, 2) = H(2, 1) = s.tyz;
  if (s.dist > 0) {
    const double inv = 1.0 / s.dist, inv3 = inv * inv * inv;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        if (!s.in[j] && !s.in[k]) H(j, k) += (j == k ? inv : 0.0) - s.e[j] * s.e[k] * inv3;
  }
  return H;
}

// phi(x), its gradient and optionally its Hessian.
inline double sdf_eval(const SdfGrid& g, const Vec3& x, Vec3& grad, Mat3* hess) {
  const SdfSample s = sdf_sample(g, x);
  grad = s.grad;
  if (hess) *hess = sdf_hessian(s);
  return s.phi;
}

}  // namespace graspd
