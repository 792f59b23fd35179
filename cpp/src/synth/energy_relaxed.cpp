// The relaxed task loss and the physics-violation loss (synth/energy_terms.hpp): one pass of
// the relaxed kernel (synth/relaxed_kernel.hpp) over the posed points serves both; forward
// and adjoint.
#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "sdf/grid_sample_block.hpp"
#include "synth/energy_terms.hpp"

namespace graspd {

std::vector<RelaxedState::Sim> relaxed_sims(const SimParams& S) {
  std::vector<RelaxedState::Sim> sims(size_t(S.num_sims()));
  for (int m = 0; m < S.num_sims(); ++m) {
    const double* u = S.initial.data() + 6 * m;
    sims[size_t(m)] = RelaxedState::Sim{Vec3(u[0], u[1], u[2]), Vec3(u[3], u[4], u[5])};
  }
  return sims;
}

std::vector<RelaxedState::Group> group_sims(const std::vector<RelaxedState::Sim>& sims) {
  const int M = int(sims.size());
  std::vector<RelaxedState::Group> groups;
  std::vector<bool> used(M, false);
  for (int m = 0; m < M; ++m) {
    if (used[m]) continue;
    used[m] = true;
    if (sims[m].w.isZero(0) && sims[m].v.isZero(0)) continue;  // at rest
    int pair = -1;  // (-v, -w): the velocity at every point flips, and so does friction
    for (int k = m + 1; k < M && pair < 0; ++k)
      if (!used[k] && sims[k].v == -sims[m].v && sims[k].w == -sims[m].w) pair = k;
    if (pair >= 0) used[pair] = true;
    groups.push_back(RelaxedState::Group{m, pair});
  }
  return groups;
}

void relaxed_contact(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* lam, bool for_adjoint,
                     Simd simd, EnergyPoints& pt, RelaxedState& st) {
  const ContactParams& P = s.contact;
  const SimParams& S = s.sim;
  const int np = h.num_points();
  st.sims = relaxed_sims(S);
  st.groups = group_sims(st.sims);
  if (int(st.groups.size()) > kMaxSimGroups)  // (setups from the C ABI are checked before)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "too many initial object velocities: at most ", kMaxSimGroups,
         " apart from rest (a velocity and its opposite count once)");
  RelaxedConsts& kc = st.kc;
  kc.r = P.r, kc.k_n = P.k_n, kc.k_f = P.k_f, kc.mu = P.mu, kc.alpha = P.alpha, kc.inv_F = 1.0 / s.F_ref;
  for (int k = 0; k < 3; ++k) kc.com[k] = S.com[k];
  kc.num_groups = int(st.groups.size());
  for (int k = 0; k < kc.num_groups; ++k) {
    const RelaxedState::Sim& sm = st.sims[st.groups[k].m];
    for (int a = 0; a < 3; ++a) kc.groups[k].v[a] = sm.v[a], kc.groups[k].w[a] = sm.w[a];
    kc.groups[k].spin = !sm.w.isZero(0);
  }
  // The points' SDF samples (with second-derivative fields when the gradient is wanted;
  // kept for the adjoint), then the kernel's sums.
  std::copy(lam, lam + np, pt.lam);
  SdfBlockHessian H;
  H.txy = pt.txy, H.txz = pt.txz, H.tyz = pt.tyz, H.ex = pt.ex, H.ey = pt.ey, H.ez = pt.ez, H.dist = pt.dist;
  H.in = pt.in.data();
  if (pt.cache_of != g.values.data()) {
    std::fill(pt.cell.begin(), pt.cell.end(), -1);
    pt.cache_of = g.values.data();
  }
  SdfCornerCache cache{pt.cell.data(), pt.corners.data()};
  sdf_sample_block(g, np, pt.x, pt.y, pt.z, pt.phi, pt.gx, pt.gy, pt.gz, for_adjoint ? &H : nullptr, &cache);
  RelaxedPoints& kp = st.kp;
  kp.n = pt.n_pad;
  kp.x = pt.x, kp.y = pt.y, kp.z = pt.z, kp.phi = pt.phi, kp.gx = pt.gx, kp.gy = pt.gy, kp.gz = pt.gz;
  kp.lam = pt.lam, kp.txy = pt.txy, kp.txz = pt.txz, kp.tyz = pt.tyz, kp.ex = pt.ex, kp.ey = pt.ey, kp.ez = pt.ez;
  kp.dist = pt.dist, kp.in = pt.in.data();
  relaxed_sums(kc, kp, st.sums, simd);
}

void adj_relaxed_contact(const HandModel& h, const RelaxedState& st, const RelaxedAdjoint& a, Simd simd,
                         EnergyPoints& pt, double* adj_lam, Vec3* F, Vec3* M) {
  adj_relaxed_sums(st.kc, st.kp, a, pt.adj_lam, pt.ax, pt.ay, pt.az, simd);
  std::copy(pt.adj_lam, pt.adj_lam + h.num_points(), adj_lam);
  for (int l = 0; l < h.num_links(); ++l) {  // per-link spatial adjoints: sum of f, x x f
    double f0 = 0, f1 = 0, f2 = 0, t0 = 0, t1 = 0, t2 = 0;
    const double *X = pt.x, *Y = pt.y, *Z = pt.z, *AX = pt.ax, *AY = pt.ay, *AZ = pt.az;
#pragma omp simd reduction(+ : f0, f1, f2, t0, t1, t2)
    for (int i = h.link_point_begin[l]; i < h.link_point_begin[l + 1]; ++i) {
      f0 += AX[i], f1 += AY[i], f2 += AZ[i];
      t0 += Y[i] * AZ[i] - Z[i] * AY[i];
      t1 += Z[i] * AX[i] - X[i] * AZ[i];
      t2 += X[i] * AY[i] - Y[i] * AX[i];
    }
    F[l] += Vec3(f0, f1, f2);
    M[l] += Vec3(t0, t1, t2);
  }
}

double task_loss(const EnergySetup& s, RelaxedState& st) {
  const SimParams& S = s.sim;
  const int M = S.num_sims();
  const RelaxedSums& sums = st.sums;
  st.F.assign(M, Vec3::Zero());
  st.T.assign(M, Vec3::Zero());
  const Vec3 Fn(sums.Fn), Tn(sums.Tn);  // the prescribed normal forces, the same in every simulation
  for (int k = 0; k < st.kc.num_groups; ++k) {
    const RelaxedState::Group& gp = st.groups[k];
    st.F[gp.m] += Vec3(sums.F[k]);
    st.T[gp.m] += Vec3(sums.T[k]);
    if (gp.m2 >= 0) {  // friction of -u is exactly -ft
      st.F[gp.m2] -= Vec3(sums.F[k]);
      st.T[gp.m2] -= Vec3(sums.T[k]);
    }
  }
  for (int m = 0; m < M; ++m) {
    st.F[m] += Fn;
    st.T[m] += Tn;
  }
  st.inertia.compute(S.inertia);
  st.step.resize(M);
  st.speed.resize(M);
  double task = 0;
  for (int m = 0; m < M; ++m) {
    st.step[m] = euler_step(S.dt, S.mass, S.gravity, st.inertia, st.sims[m].v, st.sims[m].w, st.F[m], st.T[m]);
    st.speed[m] = object_speed(S.length, st.step[m]);
    task += st.speed[m];
  }
  return M ? task / (M * s.v_ref) : 0.0;
}

void adj_task_loss(const EnergySetup& s, const RelaxedState& st, double adj_task, RelaxedAdjoint& a) {
  const SimParams& S = s.sim;
  const int M = S.num_sims();
  std::vector<Vec3> A(M, Vec3::Zero()), B(M, Vec3::Zero());  // adjoints of F[m], T[m]
  for (int m = 0; m < M; ++m) {
    Vec3 gv1 = Vec3::Zero(), gw1 = Vec3::Zero();
    adj_object_speed(S.length, st.step[m], st.speed[m], adj_task / (M * s.v_ref), gv1, gw1);
    adj_euler_step(S.dt, S.mass, st.inertia, gv1, gw1, A[m], B[m]);
  }
  // F[m] = Fn + (+-) the friction of its group: the sums over simulations, and per group.
  for (int m = 0; m < M; ++m)
    for (int k = 0; k < 3; ++k) a.SA[k] += A[m][k], a.SB[k] += B[m][k];
  for (int k = 0; k < st.kc.num_groups; ++k) {
    const RelaxedState::Group& gp = st.groups[k];
    const Vec3 gA = gp.m2 >= 0 ? Vec3(A[gp.m] - A[gp.m2]) : A[gp.m];
    const Vec3 gB = gp.m2 >= 0 ? Vec3(B[gp.m] - B[gp.m2]) : B[gp.m];
    for (int c = 0; c < 3; ++c) a.gA[k][c] += gA[c], a.gB[k][c] += gB[c];
  }
}

double phys_loss(const RelaxedState& st) { return std::sqrt(st.sums.S2); }

void adj_phys_loss(double phys, double adj_phys, RelaxedAdjoint& a) {
  if (phys > 0) a.ge_scale += adj_phys / phys;
}

}  // namespace graspd
