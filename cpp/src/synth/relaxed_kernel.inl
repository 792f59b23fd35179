// The kernels of synth/relaxed_kernel.hpp as templates over lane traits L
// (common/lanes_scalar.hpp, common/lanes_avx2.hpp). Included, inside an anonymous
// namespace in namespace graspd, by relaxed_kernel.cpp (one lane) and
// relaxed_kernel_avx2.cpp (four), after the traits and common/lanes_vec3.hpp; it
// includes nothing itself.
// Forward and adjoint side by side; the math is that of energy.cpp's comments.

// Forward: see RelaxedSums. Per point, with n = grad / |grad| and r = x - com:
//   e = (|f_n| - lam) / F_ref,  |f_n| = -k_n min(phi - r, 0)
//   prescribed normal force -lam n; per group, Coulomb friction at velocity vel = v + w x r:
//   ft = -min(k_f |vt|, mu lam) vt / |vt|,  vt = vel - (vel . n) n
// Points with lam = 0 (or no gradient) add nothing but e^2.
template <class L>
void relaxed_sums_lanes(const RelaxedConsts& c, const RelaxedPoints& p, RelaxedSums& out) {
  using V = typename L::V;
  using M = typename L::M;
  using W3 = V3<V>;
  const V zero = L::set1(0.0), one = L::set1(1.0), r0 = L::set1(c.r), kn = L::set1(c.k_n), kf = L::set1(c.k_f),
          mu = L::set1(c.mu), invF = L::set1(c.inv_F), tiny = L::set1(1e-24);
  const W3 com = bcast3<L>(c.com), z3{zero, zero, zero};
  const int G = c.num_groups;
  W3 vk[kMaxSimGroups], wk[kMaxSimGroups], F[kMaxSimGroups], T[kMaxSimGroups];
  for (int k = 0; k < G; ++k) {
    vk[k] = bcast3<L>(c.groups[k].v);
    wk[k] = bcast3<L>(c.groups[k].w);
    F[k] = T[k] = z3;
  }
  V S2 = zero;
  W3 Fn = z3, Tn = z3;
  for (int i = 0; i < p.n; i += L::W) {
    const V lam = L::load(p.lam + i);
    const V d = L::load(p.phi + i) - r0;
    const V fn = L::sel(L::lt(d, zero), -(kn * d), zero);
    const V e = (fn - lam) * invF;
    S2 = S2 + e * e;
    const W3 g = load3<L>(p.gx, p.gy, p.gz, i);
    const V ng2 = dot(g, g);
    const M on = L::both(L::gt(ng2, tiny), L::ne(lam, zero));
    if (L::none(on)) continue;
    const V l = L::sel(on, lam, zero);
    const W3 n = scale(L::sel(on, one / L::sqrt(ng2), zero), g);
    const W3 r = load3<L>(p.x, p.y, p.z, i) - com;
    const W3 fni = scale(-l, n);
    Fn = Fn + fni;
    Tn = add_cross(Tn, r, fni);
    const V cap = mu * l;
    for (int k = 0; k < G; ++k) {
      W3 vel = vk[k];
      if (c.groups[k].spin) vel = add_cross(vel, wk[k], r);
      const W3 vt = vel - scale(dot(vel, n), n);
      const V s = L::sqrt(dot(vt, vt));
      const M moving = L::gt(s, zero);
      const V coef = L::sel(L::both(L::gt(kf * s, cap), moving), -(cap / s), L::sel(moving, -kf, zero));
      const W3 ft = scale(coef, vt);
      F[k] = F[k] + ft;
      T[k] = add_cross(T[k], r, ft);
    }
  }
  out.S2 = L::sum(S2);
  sum3<L>(Fn, out.Fn);
  sum3<L>(Tn, out.Tn);
  for (int k = 0; k < G; ++k) {
    sum3<L>(F[k], out.F[k]);
    sum3<L>(T[k], out.T[k]);
  }
}

// Adjoint: per point, dL/dlam and dL/dx (through phi, grad phi and its Hessian, and r).
template <class L>
void adj_relaxed_sums_lanes(const RelaxedConsts& c, const RelaxedPoints& p, const RelaxedAdjoint& a, double* adj_lam,
                            double* ax, double* ay, double* az) {
  using V = typename L::V;
  using M = typename L::M;
  using W3 = V3<V>;
  const V zero = L::set1(0.0), one = L::set1(1.0), r0 = L::set1(c.r), kn = L::set1(c.k_n), kf = L::set1(c.k_f),
          mu = L::set1(c.mu), invF = L::set1(c.inv_F), tiny = L::set1(1e-24), leak = L::set1(c.alpha),
          ge_scale = L::set1(a.ge_scale);
  const W3 com = bcast3<L>(c.com), SA = bcast3<L>(a.SA), SB = bcast3<L>(a.SB), z3{zero, zero, zero};
  const int G = c.num_groups;
  W3 vk[kMaxSimGroups], wk[kMaxSimGroups], gA[kMaxSimGroups], gB[kMaxSimGroups];
  for (int k = 0; k < G; ++k) {
    vk[k] = bcast3<L>(c.groups[k].v);
    wk[k] = bcast3<L>(c.groups[k].w);
    gA[k] = bcast3<L>(a.gA[k]);
    gB[k] = bcast3<L>(a.gB[k]);
  }
  for (int i = 0; i < p.n; i += L::W) {
    const V lam = L::load(p.lam + i);
    const V d = L::load(p.phi + i) - r0;
    const M pen = L::lt(d, zero);
    const V fn = L::sel(pen, -(kn * d), zero);
    const V ge = ge_scale * (fn - lam) * invF;
    V al = -(ge * invF);
    // leaky derivative of |f_n| = -k_n min(d, 0)
    const V gd = ge * invF * -kn * L::sel(pen, one, leak);
    const W3 g = load3<L>(p.gx, p.gy, p.gz, i);
    W3 gx = scale(gd, g);
    const V ng2 = dot(g, g);
    const M ok = L::gt(ng2, tiny);
    if (!L::none(ok)) {
      const V inv_ng = L::sel(ok, one / L::sqrt(ng2), zero);
      const W3 n = scale(inv_ng, g);
      const W3 r = load3<L>(p.x, p.y, p.z, i) - com;
      const W3 G0 = add_cross(SA, SB, r);  // adjoint of the normal force, summed over simulations
      V gl = -dot(G0, n);
      if (L::none(L::both(ok, L::ne(lam, zero)))) {
        // No prescribed force in any lane: only d/dlam (at lam = 0 friction is at its cap
        // 0, the capped branch, where k_f |vt| > 0 as below), nothing through x.
        for (int k = 0; k < G; ++k) {
          W3 vel = vk[k];
          if (c.groups[k].spin) vel = add_cross(vel, wk[k], r);
          const W3 vt = vel - scale(dot(vel, n), n);
          const V s = L::sqrt(dot(vt, vt));
          const W3 gf = add_cross(gA[k], gB[k], r);
          gl = gl - L::sel(L::gt(kf * s, zero), mu * dot(gf, vt) / s, zero);
        }
      } else {
        const V l = L::sel(ok, lam, zero), cap = mu * l;
        W3 gn = scale(-l, G0);
        W3 grr = cross(scale(-l, n), SB);
        for (int k = 0; k < G; ++k) {
          W3 vel = vk[k];
          if (c.groups[k].spin) vel = add_cross(vel, wk[k], r);
          const V vn = dot(vel, n);
          const W3 vt = vel - scale(vn, n);
          const V s2 = dot(vt, vt);
          const W3 gf = add_cross(gA[k], gB[k], r);  // a pair sees +ft and -ft: gA, gB are differences
          const M moving = L::gt(s2, zero);
          const V inv_s = L::sel(moving, one / L::sqrt(s2), zero);
          const M capped = L::both(L::gt(kf * (s2 * inv_s), cap), moving);
          // ft = a vt: a = -cap / |vt| at the cap, -k_f below it. d/dvt = a gf - b vt, with
          // b = a (vt . gf) / |vt|^2 at the cap (0 below); d/dcap = -(vt . gf) / |vt|.
          const V pin = dot(vt, gf) * inv_s;
          const V af = L::sel(capped, -(cap * inv_s), L::sel(moving, -kf, zero));
          const V b = L::sel(capped, af * pin * inv_s, zero);
          const W3 ft = scale(af, vt);
          const W3 gvt = scale(af, gf) - scale(b, vt);
          gl = gl - L::sel(capped, mu * pin, zero);
          const V gvtn = af * dot(gf, n);  // gvt . n, as vt . n = 0
          gn = gn - scale(gvtn, vel) - scale(vn, gvt);
          grr = add_cross(grr, ft, gB[k]);
          if (c.groups[k].spin) grr = add_cross(grr, gvt - scale(gvtn, n), wk[k]);
        }
        // through n = grad / |grad|, then the Hessian of phi (sdf_hessian from the fields)
        const W3 gg = scale(inv_ng, gn - scale(dot(n, gn), n));
        const W3 Hg = sdf_hessian_times<L>(p, i, gg);
        gx = gx + sel3<L>(ok, grr + Hg, z3);
      }
      al = al + L::sel(ok, gl, zero);
    }
    L::store(adj_lam + i, al);
    L::store(ax + i, gx.x);
    L::store(ay + i, gx.y);
    L::store(az + i, gx.z);
  }
}
