#include "synth/energy.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "sdf/grid_sample_block.hpp"
#include "synth/relaxed_kernel.hpp"

namespace graspd {

void EnergyPoints::resize(const HandModel& h) {
  const int np = h.num_points();
  if (hand_of == &h && np == n && !buf.empty()) return;
  hand_of = &h;
  n = np;
  n_pad = (np + 3) / 4 * 4;
  constexpr int kArrays = 19;
  buf.assign(size_t(kArrays) * size_t(n_pad), 0.0);
  in.assign(size_t(n_pad), 7);
  double** arrays[kArrays] = {&x,  &y,  &z,   &phi, &gx,  &gy,      &gz, &txy, &txz, &tyz,
                              &ex, &ey, &ez, &dist, &lam, &adj_lam, &ax, &ay,  &az};
  for (int k = 0; k < kArrays; ++k) *arrays[k] = buf.data() + size_t(k) * size_t(n_pad);
  for (int i = n; i < n_pad; ++i) phi[i] = 1e30;  // the padding: far away, lambda = 0, no gradient
  cell.assign(size_t(n_pad), -1);
  corners.assign(size_t(8) * size_t(n_pad), 0.f);
  cache_of = nullptr;
}

void EnergySetup::finish() {
  double v = 0;
  for (int m = 0; m < sim.num_sims(); ++m) {
    const double* u = sim.initial.data() + 6 * m;
    v = std::max(v, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
    v = std::max(v, sim.length * std::sqrt(u[3] * u[3] + u[4] * u[4] + u[5] * u[5]));
  }
  v_ref = v > 0 ? v : 0.01;
  F_ref = sim.mass * v_ref / sim.dt;
}

namespace {

struct Sim {
  Vec3 v, w;  // initial linear (at com) and angular velocity
};

// Simulations grouped by how friction enters: at rest (none), opposite pairs ((v, w) and
// (-v, -w): one friction evaluation serves both, with opposite signs) and the rest.
struct SimGroup {
  int m, m2;  // m2 = -1: a single simulation
};
std::vector<SimGroup> group_sims(const std::vector<Sim>& sims) {
  const int M = int(sims.size());
  std::vector<SimGroup> groups;
  std::vector<bool> used(M, false);
  for (int m = 0; m < M; ++m) {
    if (used[m]) continue;
    used[m] = true;
    if (sims[m].w.isZero(0) && sims[m].v.isZero(0)) continue;  // at rest
    int pair = -1;  // (-v, -w): the velocity at every point flips, and so does friction
    for (int k = m + 1; k < M && pair < 0; ++k)
      if (!used[k] && sims[k].v == -sims[m].v && sims[k].w == -sims[m].w) pair = k;
    if (pair >= 0) used[pair] = true;
    groups.push_back(SimGroup{m, pair});
  }
  return groups;
}

std::vector<Sim> sims_of(const SimParams& S) {
  std::vector<Sim> sims(size_t(S.num_sims()));
  for (int m = 0; m < S.num_sims(); ++m) {
    const double* u = S.initial.data() + 6 * m;
    sims[size_t(m)] = Sim{Vec3(u[0], u[1], u[2]), Vec3(u[3], u[4], u[5])};
  }
  return sims;
}

struct TaskState {
  std::vector<Sim> sims;
  std::vector<Vec3> F, T;  // per simulation: net force [N], torque about com [N m]
  std::vector<Vec3> A, B;  // their adjoints
};

}  // namespace

int energy_num_sim_groups(const SimParams& sim) { return int(group_sims(sims_of(sim)).size()); }

void grasp_energy(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* params,
                  const double* weights_in, const bool* need_in, double* terms, double* grad, EnergyWork& w,
                  EnergyWeigh weigh, void* weigh_user) {
  const int nd = h.num_dofs(), np = h.num_points();
  const double* base = params;
  const double* q = params + 7;
  const double* lam = s.relaxed ? params + 7 + nd : nullptr;
  const ContactParams& P = s.contact;
  const SimParams& S = s.sim;
  const int M = S.num_sims();
  bool need[kNumTerms];
  double weights[kNumTerms];
  for (int k = 0; k < kNumTerms; ++k) {
    weights[k] = weights_in ? weights_in[k] : 0.0;
    need[k] = need_in ? need_in[k] : (k != kTermGrasp || weights[k] != 0);
    terms[k] = 0;
  }
  if (!s.relaxed) need[kTermTask] = need[kTermPhys] = false;
  auto wt = [&](int k) { return weights[k]; };
  if (grad) std::fill(grad, grad + energy_num_params(h, s), 0.0);
  double* adj_base = grad;
  double* adj_q = grad ? grad + 7 : nullptr;
  double* adj_lam = grad && s.relaxed ? grad + 7 + nd : nullptr;

  // ---- forward: joint range and limits, self-collision, L_grasp ----
  if (need[kTermRange] || need[kTermLimit]) {
    double rr = 0, lim = 0;
    for (int j = 0; j < nd; ++j) {
      const double mid = 0.5 * (h.dof_lower[j] + h.dof_upper[j]);
      rr += (q[j] - mid) * (q[j] - mid);
      lim += std::max(q[j] - h.dof_upper[j], 0.0) + std::max(h.dof_lower[j] - q[j], 0.0);
    }
    terms[kTermRange] = std::sqrt(rr);
    terms[kTermLimit] = lim;
  }
  w.hand.resize(h.num_links());
  fk_link_poses(h, base, q, w.hand.poses.data());
  // The points in the object frame, as structure of arrays (for self-collision and the
  // relaxed terms).
  EnergyPoints& pt = w.pts;
  const bool relaxed_terms = need[kTermTask] || need[kTermPhys];
  if (relaxed_terms || need[kTermInter]) {
    pt.resize(h);
    for (int l = 0; l < h.num_links(); ++l) {  // x = R x_local + p (see transform_points.hpp)
      const Mat3& R = w.hand.poses[l].R;
      const Vec3& t = w.hand.poses[l].p;
      const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
      const double r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2), t0 = t.x(), t1 = t.y(), t2 = t.z();
      double *__restrict X = pt.x, *__restrict Y = pt.y, *__restrict Z = pt.z;
      // the points in their link frames, as x, y, z arrays (np each)
      const double *__restrict lx = h.point_local_soa.data(), *__restrict ly = lx + np, *__restrict lz = ly + np;
#pragma omp simd
      for (int i = h.link_point_begin[l]; i < h.link_point_begin[l + 1]; ++i) {
        X[i] = r00 * lx[i] + r01 * ly[i] + r02 * lz[i] + t0;
        Y[i] = r10 * lx[i] + r11 * ly[i] + r12 * lz[i] + t1;
        Z[i] = r20 * lx[i] + r21 * ly[i] + r22 * lz[i] + t2;
      }
    }
  }
  double E_inter = 0;
  if (need[kTermInter]) {
    const double* world[3] = {pt.x, pt.y, pt.z};
    E_inter = hand_self_collision_contacts(h, P.k_n, w.hand.poses.data(), grad ? &w.self : nullptr, world);
    terms[kTermInter] = std::sqrt(2 * E_inter) / s.F_ref;
  }
  if (need[kTermGrasp]) terms[kTermGrasp] = grasp_metric(h, g, P, S, base, q, nullptr, w.hand) / s.v_ref;
  // Adjoints of the terms above, once the weights are known. Self-collision adds to the
  // per-link spatial adjoints w.hand.F, M, which the relaxed pass below adds to as well; one
  // sweep through the tree then turns them into d/d(base, q).
  auto heuristic_adjoints = [&]() {
    if (!grad) return;
    if (need[kTermRange] || need[kTermLimit]) {
      const double range = terms[kTermRange];
      for (int j = 0; j < nd; ++j) {
        const double mid = 0.5 * (h.dof_lower[j] + h.dof_upper[j]);
        if (range > 0) adj_q[j] += wt(kTermRange) * (q[j] - mid) / range;
        if (q[j] > h.dof_upper[j]) adj_q[j] += wt(kTermLimit);
        if (q[j] < h.dof_lower[j]) adj_q[j] -= wt(kTermLimit);
      }
    }
    if (need[kTermGrasp] && wt(kTermGrasp) != 0)  // its own sweep, through w.hand's scratch
      adj_grasp_metric(h, g, P, S, base, q, adj_base, adj_q, wt(kTermGrasp) / s.v_ref, w.hand);
    for (int l = 0; l < h.num_links(); ++l) w.hand.F[l] = w.hand.M[l] = Vec3::Zero();
    const double f = std::sqrt(2 * E_inter);
    if (need[kTermInter] && f > 0 && wt(kTermInter) != 0)
      adj_self_collision_contacts(w.self, P.k_n, wt(kTermInter) / (s.F_ref * f), w.hand.F.data(), w.hand.M.data());
  };

  if (!relaxed_terms) {
    if (weigh) weigh(terms, weights, weigh_user);
    heuristic_adjoints();
    if (grad) adj_fk_link_poses(h, base, q, w.hand.poses.data(), w.hand.F.data(), w.hand.M.data(), adj_base, adj_q);
    return;
  }

  // ---- relaxed task and physics violation: forward ----
  TaskState ts;
  ts.sims = sims_of(S);
  ts.F.assign(M, Vec3::Zero());
  ts.T.assign(M, Vec3::Zero());
  const std::vector<SimGroup> groups = group_sims(ts.sims);
  if (int(groups.size()) > kMaxSimGroups)  // (setups from the C ABI are checked before)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "too many initial object velocities: at most ", kMaxSimGroups,
         " apart from rest (a velocity and its opposite count once)");
  const double F = s.F_ref, inv_F = 1.0 / F;
  RelaxedConsts kc;
  kc.r = P.r, kc.k_n = P.k_n, kc.k_f = P.k_f, kc.mu = P.mu, kc.alpha = P.alpha, kc.inv_F = inv_F;
  for (int k = 0; k < 3; ++k) kc.com[k] = S.com[k];
  kc.num_groups = int(groups.size());
  for (int k = 0; k < kc.num_groups; ++k) {
    const Sim& sm = ts.sims[groups[k].m];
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
  sdf_sample_block(g, np, pt.x, pt.y, pt.z, pt.phi, pt.gx, pt.gy, pt.gz, grad ? &H : nullptr, &cache);
  RelaxedPoints kp;
  kp.n = pt.n_pad;
  kp.x = pt.x, kp.y = pt.y, kp.z = pt.z, kp.phi = pt.phi, kp.gx = pt.gx, kp.gy = pt.gy, kp.gz = pt.gz;
  kp.lam = pt.lam, kp.txy = pt.txy, kp.txz = pt.txz, kp.tyz = pt.tyz, kp.ex = pt.ex, kp.ey = pt.ey, kp.ez = pt.ez;
  kp.dist = pt.dist, kp.in = pt.in.data();
  RelaxedSums sums;
  relaxed_forward(kc, kp, sums);
  const Vec3 Fn(sums.Fn), Tn(sums.Tn);  // the prescribed normal forces, the same in every simulation
  for (int k = 0; k < kc.num_groups; ++k) {
    const SimGroup& gp = groups[k];
    ts.F[gp.m] += Vec3(sums.F[k]);
    ts.T[gp.m] += Vec3(sums.T[k]);
    if (gp.m2 >= 0) {  // friction of -u is exactly -ft
      ts.F[gp.m2] -= Vec3(sums.F[k]);
      ts.T[gp.m2] -= Vec3(sums.T[k]);
    }
  }
  for (int m = 0; m < M; ++m) {
    ts.F[m] += Fn;
    ts.T[m] += Tn;
  }
  const double Lp = std::sqrt(sums.S2);
  terms[kTermPhys] = Lp;
  const Mat3 Iinv = S.inertia.inverse();
  ts.A.assign(M, Vec3::Zero());
  ts.B.assign(M, Vec3::Zero());
  std::vector<double> Ls(M);
  std::vector<Vec3> v1s(M), w1s(M);  // final velocities
  double task = 0;
  for (int m = 0; m < M; ++m) {
    v1s[m] = ts.sims[m].v + S.dt * (ts.F[m] / S.mass + S.gravity);
    w1s[m] = ts.sims[m].w + S.dt * (Iinv * ts.T[m]);
    Ls[m] = std::sqrt(v1s[m].squaredNorm() + S.length * S.length * w1s[m].squaredNorm());
    task += Ls[m];
  }
  terms[kTermTask] = M ? task / (M * s.v_ref) : 0.0;
  if (weigh) weigh(terms, weights, weigh_user);
  heuristic_adjoints();
  if (!grad) return;
  for (int m = 0; m < M; ++m) {
    const Vec3& v1 = v1s[m];
    const Vec3& w1 = w1s[m];
    const double Lm = Ls[m];
    if (Lm > 0) {
      const double gL = wt(kTermTask) / (M * s.v_ref);
      ts.A[m] = (S.dt / S.mass) * (gL * v1 / Lm);
      ts.B[m] = S.dt * (Iinv.transpose() * (gL * S.length * S.length * w1 / Lm));
    }
  }

  // ---- adjoint, from the kept samples ----
  RelaxedAdjoint ka;
  Vec3 SA = Vec3::Zero(), SB = Vec3::Zero();
  for (int m = 0; m < M; ++m) SA += ts.A[m], SB += ts.B[m];
  for (int k = 0; k < 3; ++k) ka.SA[k] = SA[k], ka.SB[k] = SB[k];
  for (int k = 0; k < kc.num_groups; ++k) {
    const SimGroup& gp = groups[k];
    const Vec3 gA = gp.m2 >= 0 ? Vec3(ts.A[gp.m] - ts.A[gp.m2]) : ts.A[gp.m];
    const Vec3 gB = gp.m2 >= 0 ? Vec3(ts.B[gp.m] - ts.B[gp.m2]) : ts.B[gp.m];
    for (int a = 0; a < 3; ++a) ka.gA[k][a] = gA[a], ka.gB[k][a] = gB[a];
  }
  ka.ge_scale = Lp > 0 ? wt(kTermPhys) / Lp : 0.0;
  relaxed_adjoint(kc, kp, ka, pt.adj_lam, pt.ax, pt.ay, pt.az);
  std::copy(pt.adj_lam, pt.adj_lam + np, adj_lam);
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
    w.hand.F[l] += Vec3(f0, f1, f2);
    w.hand.M[l] += Vec3(t0, t1, t2);
  }
  adj_fk_link_poses(h, base, q, w.hand.poses.data(), w.hand.F.data(), w.hand.M.data(), adj_base, adj_q);
}

}  // namespace graspd
