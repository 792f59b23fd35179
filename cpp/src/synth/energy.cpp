#include "synth/energy.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/fk.hpp"
#include "synth/energy_terms.hpp"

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

int energy_num_sim_groups(const SimParams& sim) { return int(group_sims(relaxed_sims(sim)).size()); }

namespace {

// The hand's points in the object frame, as structure of arrays: x = R x_local + p per link
// (see transform_points.hpp).
void pose_points(const HandModel& h, const std::vector<Pose>& poses, EnergyPoints& pt) {
  const int np = h.num_points();
  pt.resize(h);
  for (int l = 0; l < h.num_links(); ++l) {
    const Mat3& R = poses[l].R;
    const Vec3& t = poses[l].p;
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

}  // namespace

void grasp_energy(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* params,
                  const double* weights_in, const bool* need_in, double* terms, double* grad, EnergyWork& w,
                  EnergyWeigh weigh, void* weigh_user) {
  const int nd = h.num_dofs();
  const double* base = params;
  const double* q = params + 7;
  const double* lam = s.relaxed ? params + 7 + nd : nullptr;
  bool need[kNumTerms];
  double weights[kNumTerms];
  for (int k = 0; k < kNumTerms; ++k) {
    weights[k] = weights_in ? weights_in[k] : 0.0;
    need[k] = need_in ? need_in[k] : (k != kTermGrasp || weights[k] != 0);
    terms[k] = 0;
  }
  if (!s.relaxed) need[kTermTask] = need[kTermPhys] = false;
  const bool relaxed_terms = need[kTermTask] || need[kTermPhys];

  // ---- forward ----
  if (need[kTermRange]) terms[kTermRange] = range_loss(h, q);
  if (need[kTermLimit]) terms[kTermLimit] = limit_loss(h, q);
  w.hand.resize(h.num_links());
  fk_link_poses(h, base, q, w.hand.poses.data());
  if (relaxed_terms || need[kTermInter]) pose_points(h, w.hand.poses, w.pts);
  double E_inter = 0;
  if (need[kTermInter]) {
    const double* world[3] = {w.pts.x, w.pts.y, w.pts.z};
    terms[kTermInter] = inter_loss(h, s, world, grad != nullptr, w, &E_inter);
  }
  if (need[kTermGrasp]) terms[kTermGrasp] = grasp_loss(h, g, s, base, q, w.hand);
  RelaxedState rs;
  if (relaxed_terms) {
    relaxed_contact(h, g, s, lam, grad != nullptr, w.simd, w.pts, rs);
    terms[kTermPhys] = phys_loss(rs);
    terms[kTermTask] = task_loss(s, rs);
  }
  if (weigh) weigh(terms, weights, weigh_user);
  if (!grad) return;

  // ---- adjoint: d/d(base, q) directly, or through the per-link spatial adjoints w.hand.F, M
  // and one sweep through the tree at the end ----
  std::fill(grad, grad + energy_num_params(h, s), 0.0);
  double* adj_base = grad;
  double* adj_q = grad + 7;
  if (need[kTermRange]) adj_range_loss(h, q, terms[kTermRange], weights[kTermRange], adj_q);
  if (need[kTermLimit]) adj_limit_loss(h, q, weights[kTermLimit], adj_q);
  if (need[kTermGrasp]) adj_grasp_loss(h, g, s, base, q, weights[kTermGrasp], adj_base, adj_q, w.hand);
  for (int l = 0; l < h.num_links(); ++l) w.hand.F[l] = w.hand.M[l] = Vec3::Zero();  // (after adj_grasp's sweep)
  if (need[kTermInter]) adj_inter_loss(s, w, E_inter, weights[kTermInter], w.hand.F.data(), w.hand.M.data());
  if (relaxed_terms) {
    RelaxedAdjoint ka{};
    adj_task_loss(s, rs, weights[kTermTask], ka);
    adj_phys_loss(terms[kTermPhys], weights[kTermPhys], ka);
    adj_relaxed_contact(h, rs, ka, w.simd, w.pts, grad + 7 + nd, w.hand.F.data(), w.hand.M.data());
  }
  adj_fk_link_poses(h, base, q, w.hand.poses.data(), w.hand.F.data(), w.hand.M.data(), adj_base, adj_q);
}

}  // namespace graspd
