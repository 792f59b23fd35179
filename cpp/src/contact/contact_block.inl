// The kernels of contact/contact_block.hpp as templates over lane traits L
// (common/lanes_scalar.hpp, common/lanes_avx2.hpp). Included, inside an anonymous
// namespace in namespace graspd, by contact_block.cpp (one lane) and contact_block_avx2.cpp
// (four), after the traits and common/lanes_vec3.hpp; it includes nothing itself.
// Forward and adjoint side by side; the math is that of contact.hpp (contact_force_at,
// adj_contact_force_at, sdf_hessian), per lane, with branches as selections.

// What both directions need at a lane group: position, gradient, d = phi - r, the unit
// normal n (0 where |grad| <= 1e-12), and the masks of points touching (d < 0 with a
// gradient) and leaking (d >= 0 with a gradient, and alpha != 0). Contributions of the
// other lanes are selected away, never multiplied by zero (a NaN or inf stays out).
template <class L>
struct LaneSample {
  V3<typename L::V> x, g, n;
  typename L::V d, inv_ng;
  typename L::M touch, leaking;
  LaneSample(const ContactConsts& c, const ContactPoints& p, int i) {
    using V = typename L::V;
    const V zero = L::set1(0.0);
    x = load3<L>(p.x, p.y, p.z, i);
    g = load3<L>(p.gx, p.gy, p.gz, i);
    d = L::load(p.phi + i) - L::set1(c.r);
    const V ng = L::sqrt(dot(g, g));
    const typename L::M ok = L::gt(ng, L::set1(1e-12));  // as contact_force_at
    touch = L::both(ok, L::nge(d, zero));                // !(d >= 0): a NaN d touches, as there
    leaking = L::both(ok, L::ge(d, zero));
    if (c.leak == 0) leaking = L::lt(zero, zero);         // none (as adj_contact_force_at skips it)
    inv_ng = L::sel(ok, L::set1(1.0) / ng, zero);
    n = scale(inv_ng, g);
  }
};

// Friction at a touching lane: velocity v = v0 + om x x, its tangential part vt, and
// whether it sticks (k_f |vt| <= cap = -mu k_n d) or slides (ft = -cap vt / |vt|).
template <class L>
struct LaneFriction {
  V3<typename L::V> v, vt, u, ft;
  typename L::V vn, inv_st, cap;
  typename L::M stick;
  LaneFriction(const ContactConsts& c, const LaneSample<L>& s) {
    using V = typename L::V;
    const V one = L::set1(1.0), kf = L::set1(c.k_f);
    v = add_cross(bcast3<L>(c.v0), bcast3<L>(c.om), s.x);
    vn = dot(v, s.n);
    vt = v - scale(vn, s.n);
    const V st = L::sqrt(dot(vt, vt));
    cap = -(L::set1(c.mu * c.k_n) * s.d);
    stick = L::le(kf * st, cap);
    inv_st = one / L::sel(stick, one, st);  // sliding: k_f |vt| > cap > 0, so |vt| > 0
    u = scale(inv_st, vt);
    ft = sel3<L>(stick, scale(-kf, vt), scale(-cap, u));
  }
};

// The force f on the object at points x of a lane group: stored at forces (np x 3, or
// null) rows i.., and summed into the wrench: F += f, M += x x f (about the origin).
template <class L>
void scatter_point_force(const V3<typename L::V>& x, const V3<typename L::V>& f, double* forces, int i,
                         V3<typename L::V>& F, V3<typename L::V>& M) {
  if (forces) L::store_rows3(forces + 3 * i, f.x, f.y, f.z);
  F = F + f;
  M = add_cross(M, x, f);
}

// Adjoint of scatter_point_force: the force's adjoint gf = adj_f + aF + aT x x at a lane
// group, from the adjoints adj_f (np x 3, or null) of forces and (aF, aT) of the wrench.
template <class L>
V3<typename L::V> adj_scatter_point_force(const ContactConsts& c, const V3<typename L::V>& x, const double* adj_f,
                                          int i) {
  V3<typename L::V> gf = add_cross(bcast3<L>(c.aF), bcast3<L>(c.aT), x);
  if (adj_f) {
    V3<typename L::V> a;
    L::load_rows3(adj_f + 3 * i, a.x, a.y, a.z);
    gf = gf + a;
  }
  return gf;
}

template <class L>
void contact_block_lanes(const ContactConsts& c, const ContactPoints& p, int begin, int end, double* forces,
                         double* phi_out, double* Fo, double* Mo) {
  using V = typename L::V;
  using W3 = V3<V>;
  const V zero = L::set1(0.0), kn = L::set1(c.k_n);
  const W3 z3{zero, zero, zero};
  W3 F = z3, M = z3;
  for (int i = begin; i + L::W <= end; i += L::W) {
    const LaneSample<L> s(c, p, i);
    if (phi_out) L::store(phi_out + i, s.d);
    if (L::none(s.touch)) {
      if (forces) L::zero_rows3(forces + 3 * i);
      continue;
    }
    const LaneFriction<L> fr(c, s);
    const W3 f = sel3<L>(s.touch, scale(kn * s.d, s.n) + fr.ft, z3);  // f_n = k_n d n, plus friction
    scatter_point_force<L>(s.x, f, forces, i, F, M);
  }
  double t[3];
  sum3<L>(F, t);
  for (int k = 0; k < 3; ++k) Fo[k] += t[k];
  sum3<L>(M, t);
  for (int k = 0; k < 3; ++k) Mo[k] += t[k];
}

// Adjoint, per lane: gf = adj_f + aF + aT x x (adj_scatter_point_force: the force's adjoint,
// the wrench's included),
//   leaking:  dL/dx = alpha k_n (gf . n) grad
//   touching: as adj_contact_force_at, then + f x aT (the torque x x f) + gv x om (v = v0 + om x x).
// Lane groups with no point touching (most) take a short loop of their own; those with one
// are queued and done after it, chunk by chunk, so the long path stays out of the short loop.
template <class L>
void adj_contact_block_lanes(const ContactConsts& c, const ContactPoints& p, int begin, int end, const double* adj_f,
                             double* forces_out, double* Fo, double* Mo) {
  using V = typename L::V;
  using W3 = V3<V>;
  const V zero = L::set1(0.0), leak = L::set1(c.leak);
  const W3 z3{zero, zero, zero};
  W3 F = z3, Mt = z3;    // the leaking groups' sums
  W3 Ft = z3, Mtt = z3;  // the touching groups' sums
  constexpr int kQueue = 32;
  int queue[kQueue];
  const int last = begin + (end - begin) / L::W * L::W;
  for (int chunk = begin; chunk < last; chunk += kQueue * L::W) {
    const int chunk_end = last - chunk < kQueue * L::W ? last : chunk + kQueue * L::W;
    int nq = 0;
    for (int i = chunk; i < chunk_end; i += L::W) {
      const LaneSample<L> s(c, p, i);
      if (!L::none(s.touch)) {
        queue[nq++] = i;
        continue;
      }
      const W3 gf = adj_scatter_point_force<L>(c, s.x, adj_f, i);
      const W3 g_leak = sel3<L>(s.leaking, scale(leak * dot(gf, s.n), s.g), z3);
      if (forces_out) L::zero_rows3(forces_out + 3 * i);
      F = F + g_leak;
      Mt = add_cross(Mt, s.x, g_leak);
    }
    // The groups with a point touching.
    const V kn = L::set1(c.k_n), kf = L::set1(c.k_f), mukn = L::set1(c.mu * c.k_n);
    const W3 aT = bcast3<L>(c.aT), om = bcast3<L>(c.om);
    for (int k = 0; k < nq; ++k) {
      const int i = queue[k];
      const LaneSample<L> s(c, p, i);
      const W3 gf = adj_scatter_point_force<L>(c, s.x, adj_f, i);
      const V gfn = dot(gf, s.n);
      const LaneFriction<L> fr(c, s);
      const W3 f = sel3<L>(s.touch, scale(kn * s.d, s.n) + fr.ft, z3);
      if (forces_out) L::store_rows3(forces_out + 3 * i, f.x, f.y, f.z);
      // normal force k_n d n: d/dd = k_n (gf . n), d/dn = k_n d gf
      V gm = kn * gfn;
      W3 gn = scale(kn * s.d, gf);
      // friction: sticking ft = -k_f vt; sliding ft = -cap u, u = vt / |vt|, cap = -mu k_n d
      const V gfu = dot(gf, fr.u);
      const W3 gvt = sel3<L>(fr.stick, scale(-kf, gf), scale(-(fr.cap * fr.inv_st), gf - scale(gfu, fr.u)));
      gm = gm + L::sel(fr.stick, zero, mukn * gfu);
      // vt = v - (v . n) n
      const V gvtn = dot(gvt, s.n);
      const W3 gv = gvt - scale(gvtn, s.n);
      gn = gn - scale(gvtn, fr.v) - scale(fr.vn, gvt);
      // n = grad / |grad|, then grad = grad phi(x): the Hessian (sdf_hessian from the fields)
      const W3 gg = scale(s.inv_ng, gn - scale(dot(s.n, gn), s.n));
      const W3 Hg = sdf_hessian_times<L>(p, i, gg);
      W3 g_touch = scale(gm, s.g) + Hg;
      g_touch = add_cross(g_touch, f, aT);  // wrench torque x x f
      g_touch = add_cross(g_touch, gv, om);  // v = v0 + om x x
      const W3 g_leak = sel3<L>(s.leaking, scale(leak * gfn, s.g), z3);
      const W3 gx = sel3<L>(s.touch, g_touch, g_leak);
      Ft = Ft + gx;
      Mtt = add_cross(Mtt, s.x, gx);
    }
  }
  double t[3];
  sum3<L>(F + Ft, t);
  for (int k = 0; k < 3; ++k) Fo[k] += t[k];
  sum3<L>(Mt + Mtt, t);
  for (int k = 0; k < 3; ++k) Mo[k] += t[k];
}
