// Penalty contact forces with leaky gradient and Coulomb friction (paper eqs. 3-6),
// forward and adjoint side by side, per point.
#pragma once
#include "common/math.hpp"
#include "graspd/graspd.h"
#include "sdf/grid.hpp"

namespace graspd {

struct ContactParams {
  double k_n = 1e6, k_f = 1e8, mu = 0.8, alpha = 0.1, r = 0;
};
ContactParams to_params(const graspd_contact_params* p);  // validates

// Force on the object from a hand point with object-relative velocity v, given the SDF
// sample there: d = phi - r and grad phi.
inline Vec3 contact_force_at(const ContactParams& P, double d, const Vec3& grad, const Vec3& v) {
  const double ng = grad.norm();
  if (d >= 0 || !(ng > 1e-12)) return Vec3::Zero();  // no normal force, so no friction
  const Vec3 n = grad * (1.0 / ng);
  const Vec3 fn = P.k_n * d * n;
  const Vec3 vt = v - v.dot(n) * n;
  const double st = vt.norm();
  const double cap = -P.mu * P.k_n * d;
  Vec3 ft;
  if (P.k_f * st <= cap) ft = -P.k_f * vt;
  else ft = -cap * Vec3(vt / st);  // same rounding as adj_contact_force_at
  return fn + ft;
}

// Force on the object from a hand point at x [m] with object-relative velocity v.
// Returns f; writes d = phi(x) - r.
inline Vec3 contact_force(const SdfGrid& g, const ContactParams& P, const Vec3& x, const Vec3& v,
                          double* d_out) {
  const SdfSample s = sdf_sample<false>(g, x);
  const double d = s.phi - P.r;
  if (d_out) *d_out = d;
  return contact_force_at(P, d, s.grad, v);
}

// Adjoint of contact_force_at, from one SDF sample s (with its Hessian fields): forward and
// adjoint in one pass, returns f as contact_force_at does and accumulates adj_x, adj_v (may
// be null) += given adj_f. The normal-force
// path uses the leaky derivative of min(d, 0): 1 if d < 0, alpha otherwise.
inline Vec3 adj_contact_force_at(const SdfSample& s, const ContactParams& P, const Vec3& v, Vec3& adj_x,
                                 Vec3* adj_v, const Vec3& adj_f, double* d_out = nullptr) {
  const Vec3& gr = s.grad;
  const double d = s.phi - P.r;
  if (d_out) *d_out = d;
  const double ng = gr.norm();
  if (!(ng > 1e-12)) return Vec3::Zero();
  const double inv_ng = 1.0 / ng;
  const Vec3 n = gr * inv_ng;
  if (d >= 0) {
    // Only the leaked normal-force gradient: d f_n = k_n alpha dd n (m = 0, no dn term).
    if (P.alpha != 0) adj_x += (P.alpha * P.k_n * adj_f.dot(n)) * gr;
    return Vec3::Zero();
  }
  const double m = d;
  // normal force f_n = k_n m n
  const Vec3 fn = P.k_n * m * n;
  double gm = P.k_n * adj_f.dot(n);
  Vec3 gn = P.k_n * m * adj_f;
  // friction
  const double vn = v.dot(n);
  const Vec3 vt = v - vn * n;
  const double st = vt.norm();
  const double cap = -P.mu * P.k_n * m;
  Vec3 ft, gvt;
  if (P.k_f * st <= cap) {
    ft = -P.k_f * vt;
    gvt = -P.k_f * adj_f;
  } else {
    const Vec3 u = vt / st;
    ft = -cap * u;
    const double gcap = -adj_f.dot(u);
    const Vec3 gu = -cap * adj_f;
    gvt = (gu - u * u.dot(gu)) / st;
    gm += -P.mu * P.k_n * gcap;
  }
  const double gvt_n = gvt.dot(n);
  if (adj_v) *adj_v += gvt - gvt_n * n;
  gn += -gvt_n * v - vn * gvt;
  // n = gr / |gr|
  const Vec3 ggr = (gn - n * n.dot(gn)) * inv_ng;
  adj_x += gm * gr + sdf_hessian(s) * ggr;
  return fn + ft;
}

// Adjoint of contact_force: samples the grid at x (with the Hessian), returns f and d as
// contact_force does and accumulates adj_x, adj_v (may be null) += given adj_f.
inline Vec3 adj_contact_force(const SdfGrid& g, const ContactParams& P, const Vec3& x, const Vec3& v, Vec3& adj_x,
                              Vec3* adj_v, const Vec3& adj_f, double* d_out = nullptr) {
  return adj_contact_force_at(sdf_sample(g, x), P, v, adj_x, adj_v, adj_f, d_out);
}

}  // namespace graspd
