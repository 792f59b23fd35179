#include "synth/energy.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "contact/point_block.hpp"

namespace graspd {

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

// Coulomb friction on the object at a point sliding with velocity vel against normal n,
// capped at `cap` [N] (paper eq. 5): -min(k_f |v_t|, cap) v_t / |v_t|.
inline Vec3 friction(double k_f, double cap, const Vec3& vel, const Vec3& n, Vec3* u_out, bool* capped) {
  const Vec3 vt = vel - vel.dot(n) * n;
  const double s = vt.norm();
  *capped = false;
  if (!(s > 0)) return Vec3::Zero();
  if (k_f * s <= cap) return -k_f * vt;
  *capped = true;
  *u_out = vt / s;
  return -cap * *u_out;
}

// Adjoint of friction() given gf = dL/dft: accumulates into gvel, gn; returns dL/dcap.
inline double adj_friction(double k_f, double cap, const Vec3& vel, const Vec3& n, const Vec3& gf,
                           Vec3& gvel, Vec3& gn) {
  const double vn = vel.dot(n);
  const Vec3 vt = vel - vn * n;
  const double s = vt.norm();
  if (!(s > 0)) return 0;
  Vec3 gvt;
  double gcap = 0;
  if (k_f * s <= cap) {
    gvt = -k_f * gf;
  } else {
    const Vec3 u = vt / s;
    gcap = -gf.dot(u);
    const Vec3 gu = -cap * gf;
    gvt = (gu - u * u.dot(gu)) / s;
  }
  const double gvt_n = gvt.dot(n);
  gvel += gvt - gvt_n * n;
  gn += -gvt_n * vel - vn * gvt;
  return gcap;
}

struct TaskState {
  std::vector<Sim> sims;
  std::vector<Vec3> F, T;  // per simulation: net force [N], torque about com [N m]
  std::vector<Vec3> A, B;  // their adjoints
};

}  // namespace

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
  double E_inter = 0;
  if (need[kTermInter]) {
    E_inter = hand_self_collision(h, P.k_n, base, q, w.hand);
    terms[kTermInter] = std::sqrt(2 * E_inter) / s.F_ref;
  }
  if (need[kTermGrasp]) terms[kTermGrasp] = grasp_metric(h, g, P, S, base, q, nullptr, w.hand) / s.v_ref;
  // The relaxed task and physics violation need the per-point pass below first.
  auto range_limit_inter_grasp_adjoints = [&]() {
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
    const double f = std::sqrt(2 * E_inter);
    if (need[kTermInter] && f > 0 && wt(kTermInter) != 0)
      adj_hand_self_collision(h, P.k_n, base, q, adj_base, adj_q, wt(kTermInter) / (s.F_ref * f), w.hand);
    if (need[kTermGrasp] && wt(kTermGrasp) != 0)
      adj_grasp_metric(h, g, P, S, base, q, adj_base, adj_q, wt(kTermGrasp) / s.v_ref, w.hand);
  };

  if (!need[kTermTask] && !need[kTermPhys]) {
    if (weigh) weigh(terms, weights, weigh_user);
    range_limit_inter_grasp_adjoints();
    return;
  }

  // ---- relaxed task and physics violation: forward ----
  TaskState ts;
  ts.sims.resize(M);
  ts.F.assign(M, Vec3::Zero());
  ts.T.assign(M, Vec3::Zero());
  for (int m = 0; m < M; ++m) {
    const double* u = S.initial.data() + 6 * m;
    ts.sims[m] = Sim{Vec3(u[0], u[1], u[2]), Vec3(u[3], u[4], u[5])};
  }
  const double F = s.F_ref, inv_F = 1.0 / F;
  const double leak = P.alpha;
  w.hand.resize(h.num_links());
  fk_link_poses(h, base, q, w.hand.poses.data());
  double S2 = 0;
  for_each_point_block(h, g, w.hand.poses.data(), false, [&](int, int i0, const PointBlock& b) {
    for (int j = 0; j < b.n; ++j) {
      const int i = i0 + j;
      const double d = b.phi[j] - P.r;
      const double fn = d < 0 ? -P.k_n * d : 0.0;
      const double e = (fn - lam[i]) * inv_F;
      S2 += e * e;
      const double l = lam[i];
      if (l == 0) continue;
      const Vec3 gr = b.grad(j);
      const double ng = gr.norm();
      if (!(ng > 1e-12)) continue;
      const Vec3 n = gr / ng, r = b.point(j) - S.com;
      const double cap = P.mu * l;
      for (int m = 0; m < M; ++m) {
        Vec3 u;
        bool capped;
        const Vec3 f = -l * n + friction(P.k_f, cap, ts.sims[m].v + ts.sims[m].w.cross(r), n, &u, &capped);
        ts.F[m] += f;
        ts.T[m] += r.cross(f);
      }
    }
  });
  const double Lp = std::sqrt(S2);
  terms[kTermPhys] = Lp;
  const Mat3 Iinv = S.inertia.inverse();
  ts.A.assign(M, Vec3::Zero());
  ts.B.assign(M, Vec3::Zero());
  std::vector<double> Ls(M);
  double task = 0;
  for (int m = 0; m < M; ++m) {
    const Vec3 v1 = ts.sims[m].v + S.dt * (ts.F[m] / S.mass + S.gravity);
    const Vec3 w1 = ts.sims[m].w + S.dt * (Iinv * ts.T[m]);
    Ls[m] = std::sqrt(v1.squaredNorm() + S.length * S.length * w1.squaredNorm());
    task += Ls[m];
  }
  terms[kTermTask] = M ? task / (M * s.v_ref) : 0.0;
  if (weigh) weigh(terms, weights, weigh_user);
  range_limit_inter_grasp_adjoints();
  if (!grad) return;
  for (int m = 0; m < M; ++m) {
    const Vec3 v1 = ts.sims[m].v + S.dt * (ts.F[m] / S.mass + S.gravity);
    const Vec3 w1 = ts.sims[m].w + S.dt * (Iinv * ts.T[m]);
    const double Lm = Ls[m];
    if (Lm > 0) {
      const double gL = wt(kTermTask) / (M * s.v_ref);
      ts.A[m] = (S.dt / S.mass) * (gL * v1 / Lm);
      ts.B[m] = S.dt * (Iinv.transpose() * (gL * S.length * S.length * w1 / Lm));
    }
  }

  // ---- adjoint: re-sample with second derivatives ----
  const double ge_scale = Lp > 0 ? wt(kTermPhys) / Lp : 0.0;
  for (int l = 0; l < h.num_links(); ++l) w.hand.F[l] = w.hand.M[l] = Vec3::Zero();
  for_each_point_block(h, g, w.hand.poses.data(), true, [&](int link, int i0, PointBlock& b) {
    const SdfBlockHessian H = b.hessian();
    Vec3& Fl = w.hand.F[link];
    Vec3& Ml = w.hand.M[link];
    for (int j = 0; j < b.n; ++j) {
      const int i = i0 + j;
      const double d = b.phi[j] - P.r;
      const double fn = d < 0 ? -P.k_n * d : 0.0;
      const double ge = ge_scale * (fn - lam[i]) * inv_F;
      adj_lam[i] -= ge * inv_F;
      const Vec3 gr = b.grad(j);
      // leaky derivative of |f_n| = -k_n min(d, 0)
      const double gd = ge * inv_F * -P.k_n * (d < 0 ? 1.0 : leak);
      Vec3 gx = gd * gr;
      const double l = lam[i];
      const double ng = gr.norm();
      if (ng > 1e-12) {  // lambda = 0 too: d/dlambda is not zero
        const Vec3 x = b.point(j);
        const Vec3 n = gr / ng, r = x - S.com;
        const double cap = P.mu * l;
        Vec3 gn = Vec3::Zero(), grr = Vec3::Zero();
        double gl = 0;
        for (int m = 0; m < M; ++m) {
          const Vec3 vel = ts.sims[m].v + ts.sims[m].w.cross(r);
          Vec3 u;
          bool capped;
          const Vec3 f = -l * n + friction(P.k_f, cap, vel, n, &u, &capped);
          const Vec3 gf = ts.A[m] + ts.B[m].cross(r);
          grr += f.cross(ts.B[m]);
          gl += -gf.dot(n);
          gn += -l * gf;
          Vec3 gvel = Vec3::Zero();
          gl += P.mu * adj_friction(P.k_f, cap, vel, n, gf, gvel, gn);
          grr += gvel.cross(ts.sims[m].w);
        }
        adj_lam[i] += gl;
        const Vec3 ggr = (gn - n * n.dot(gn)) / ng;
        gx += grr + sdf_hessian(H.sample(j, b.phi[j], gr)) * ggr;
      }
      Fl += gx;
      Ml += b.point(j).cross(gx);
    }
  });
  adj_fk_link_poses(h, base, q, w.hand.poses.data(), w.hand.F.data(), w.hand.M.data(), adj_base, adj_q);
  (void)np;
}

}  // namespace graspd
