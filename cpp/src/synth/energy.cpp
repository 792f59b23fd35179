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
inline Vec3 friction(double k_f, double cap, const Vec3& vel, const Vec3& n) {
  const Vec3 vt = vel - vel.dot(n) * n;
  const double s = vt.norm();
  if (!(s > 0)) return Vec3::Zero();
  if (k_f * s <= cap) return -k_f * vt;
  const Vec3 u = vt / s;
  return -cap * u;
}

// friction() and its adjoint given gf = dL/dft: returns ft, accumulates into gvel, gn and
// gcap (dL/dcap).
inline Vec3 friction_adj(double k_f, double cap, const Vec3& vel, const Vec3& n, const Vec3& gf, Vec3& gvel,
                         Vec3& gn, double& gcap) {
  const double vn = vel.dot(n);
  const Vec3 vt = vel - vn * n;
  const double s = vt.norm();
  if (!(s > 0)) return Vec3::Zero();
  Vec3 gvt, ft;
  if (k_f * s <= cap) {
    ft = -k_f * vt;
    gvt = -k_f * gf;
  } else {
    const Vec3 u = vt / s;
    ft = -cap * u;
    gcap += -gf.dot(u);
    const Vec3 gu = -cap * gf;
    gvt = (gu - u * u.dot(gu)) / s;
  }
  const double gvt_n = gvt.dot(n);
  gvel += gvt - gvt_n * n;
  gn += -gvt_n * vel - vn * gvt;
  return ft;
}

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
  w.hand.resize(h.num_links());
  fk_link_poses(h, base, q, w.hand.poses.data());
  double E_inter = 0;
  if (need[kTermInter]) {
    E_inter = hand_self_collision_contacts(h, P.k_n, w.hand.poses.data(), grad ? &w.self : nullptr);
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

  if (!need[kTermTask] && !need[kTermPhys]) {
    if (weigh) weigh(terms, weights, weigh_user);
    heuristic_adjoints();
    if (grad) adj_fk_link_poses(h, base, q, w.hand.poses.data(), w.hand.F.data(), w.hand.M.data(), adj_base, adj_q);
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
  const std::vector<SimGroup> groups = group_sims(ts.sims);
  const double F = s.F_ref, inv_F = 1.0 / F;
  const double leak = P.alpha;
  double S2 = 0;
  Vec3 Fn = Vec3::Zero(), Tn = Vec3::Zero();  // the prescribed normal forces, the same in every simulation
  // One pass samples the SDF (with second derivatives when the gradient is wanted) and keeps
  // the samples for the adjoint.
  if (grad) {
    w.samples.resize(size_t(np));
    w.xs.resize(size_t(np));
  }
  for_each_point_block(h, g, w.hand.poses.data(), grad != nullptr, [&](int, int i0, PointBlock& b) {
    if (grad) {
      const SdfBlockHessian H = b.hessian();
      for (int j = 0; j < b.n; ++j) {
        w.samples[size_t(i0 + j)] = H.sample(j, b.phi[j], b.grad(j));
        w.xs[size_t(i0 + j)] = b.point(j);
      }
    }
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
      const Vec3 fn_i = -l * n;
      Fn += fn_i;
      Tn += r.cross(fn_i);
      for (const SimGroup& gp : groups) {
        const Sim& sm = ts.sims[gp.m];
        const Vec3 ft = friction(P.k_f, cap, sm.v + sm.w.cross(r), n);
        const Vec3 tt = r.cross(ft);
        ts.F[gp.m] += ft;
        ts.T[gp.m] += tt;
        if (gp.m2 >= 0) {  // friction of -u is exactly -ft
          ts.F[gp.m2] -= ft;
          ts.T[gp.m2] -= tt;
        }
      }
    }
  });
  for (int m = 0; m < M; ++m) {
    ts.F[m] += Fn;
    ts.T[m] += Tn;
  }
  const double Lp = std::sqrt(S2);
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
  Vec3 SA = Vec3::Zero(), SB = Vec3::Zero();
  for (int m = 0; m < M; ++m) SA += ts.A[m], SB += ts.B[m];
  std::vector<Vec3> gA(groups.size()), gB(groups.size());
  for (size_t k = 0; k < groups.size(); ++k) {
    const SimGroup& gp = groups[k];
    gA[k] = gp.m2 >= 0 ? Vec3(ts.A[gp.m] - ts.A[gp.m2]) : ts.A[gp.m];
    gB[k] = gp.m2 >= 0 ? Vec3(ts.B[gp.m] - ts.B[gp.m2]) : ts.B[gp.m];
  }
  const double ge_scale = Lp > 0 ? wt(kTermPhys) / Lp : 0.0;
  {
    for (int i = 0; i < np; ++i) {
      const SdfSample& smp = w.samples[size_t(i)];
      const Vec3& xi = w.xs[size_t(i)];
      Vec3& Fl = w.hand.F[h.point_link[i]];
      Vec3& Ml = w.hand.M[h.point_link[i]];
      const double d = smp.phi - P.r;
      const double fn = d < 0 ? -P.k_n * d : 0.0;
      const double ge = ge_scale * (fn - lam[i]) * inv_F;
      adj_lam[i] -= ge * inv_F;
      const Vec3& gr = smp.grad;
      // leaky derivative of |f_n| = -k_n min(d, 0)
      const double gd = ge * inv_F * -P.k_n * (d < 0 ? 1.0 : leak);
      Vec3 gx = gd * gr;
      const double l = lam[i];
      const double ng = gr.norm();
      if (ng > 1e-12 && l == 0) {
        // No prescribed force here: only d/dlambda (at lambda = 0, friction is at its cap 0,
        // the capped branch of the Coulomb law), nothing through x.
        const Vec3 n = gr / ng, r = xi - S.com;
        double gl = -(SA + SB.cross(r)).dot(n);
        for (size_t k = 0; k < groups.size(); ++k) {
          const Sim& sm = ts.sims[groups[k].m];
          const Vec3 vel = sm.v + sm.w.cross(r);
          const Vec3 vt = vel - vel.dot(n) * n;
          const double st = vt.norm();
          if (st > 0) gl -= P.mu * (gA[k] + gB[k].cross(r)).dot(vt) / st;
        }
        adj_lam[i] += gl;
      } else if (ng > 1e-12) {
        const Vec3 n = gr / ng, r = xi - S.com;
        const double cap = P.mu * l;
        Vec3 gn = Vec3::Zero(), grr = Vec3::Zero();
        // Normal part -l n, in every simulation: sum of the force adjoints.
        const Vec3 G = SA + SB.cross(r);
        grr += (-l * n).cross(SB);
        double gl = -G.dot(n);
        gn += -l * G;
        for (size_t k = 0; k < groups.size(); ++k) {
          const SimGroup& gp = groups[k];
          const Sim& sm = ts.sims[gp.m];
          const Vec3 vel = sm.v + sm.w.cross(r);
          // A pair sees +ft and -ft: its adjoint is that of +ft under the difference.
          const Vec3& DA = gA[k];
          const Vec3& DB = gB[k];
          const Vec3 gf = DA + DB.cross(r);
          Vec3 gvel = Vec3::Zero();
          double gcap = 0;
          const Vec3 ft = friction_adj(P.k_f, cap, vel, n, gf, gvel, gn, gcap);
          gl += P.mu * gcap;
          grr += ft.cross(DB);
          if (!sm.w.isZero(0)) grr += gvel.cross(sm.w);
        }
        adj_lam[i] += gl;
        const Vec3 ggr = (gn - n * n.dot(gn)) / ng;
        gx += grr + sdf_hessian(smp) * ggr;
      }
      Fl += gx;
      Ml += xi.cross(gx);
    }
  }
  adj_fk_link_poses(h, base, q, w.hand.poses.data(), w.hand.F.data(), w.hand.M.data(), adj_base, adj_q);
}

}  // namespace graspd
