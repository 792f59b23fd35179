// The heuristic loss terms (joint range, joint limits, self-collision) and L_grasp, forward
// and adjoint (synth/energy_terms.hpp).
#include "synth/energy_terms.hpp"

#include <algorithm>
#include <cmath>

namespace graspd {
namespace {

bool bounded(const HandModel& h, int j) { return std::isfinite(h.dof_lower[j]) && std::isfinite(h.dof_upper[j]); }

}  // namespace

double range_loss(const HandModel& h, const double* q) {
  double rr = 0;
  for (int j = 0; j < h.num_dofs(); ++j) {
    if (!bounded(h, j)) continue;
    const double mid = h.dof_mid(j);
    rr += (q[j] - mid) * (q[j] - mid);
  }
  return std::sqrt(rr);
}

void adj_range_loss(const HandModel& h, const double* q, double range, double adj_range, double* adj_q) {
  if (!(range > 0)) return;
  for (int j = 0; j < h.num_dofs(); ++j)
    if (bounded(h, j)) adj_q[j] += adj_range * (q[j] - h.dof_mid(j)) / range;
}

double limit_loss(const HandModel& h, const double* q) {
  double lim = 0;
  for (int j = 0; j < h.num_dofs(); ++j)
    lim += std::max(q[j] - h.dof_upper[j], 0.0) + std::max(h.dof_lower[j] - q[j], 0.0);
  return lim;
}

void adj_limit_loss(const HandModel& h, const double* q, double adj_limit, double* adj_q) {
  for (int j = 0; j < h.num_dofs(); ++j) {
    if (q[j] > h.dof_upper[j]) adj_q[j] += adj_limit;
    if (q[j] < h.dof_lower[j]) adj_q[j] -= adj_limit;
  }
}

double inter_loss(const HandModel& h, const EnergySetup& s, const double* const world[3], bool keep_contacts,
                  EnergyWork& work, double* energy) {
  const double E = hand_self_collision_contacts(h, s.contact.k_n, work.hand.poses.data(),
                                                keep_contacts ? &work.self : nullptr, world) +
                   object_in_hand_contacts(h, s.contact.k_n, s.object, work.hand.poses.data(),
                                           keep_contacts ? &work.self : nullptr);
  *energy = E;
  return std::sqrt(2 * E) / s.F_ref;
}

void adj_inter_loss(const EnergySetup& s, const EnergyWork& work, double energy, double adj_inter, Vec3* F, Vec3* M) {
  const double f = std::sqrt(2 * energy);  // d sqrt(2 E)/dE = 1 / f
  if (f > 0 && adj_inter != 0)
    adj_hand_self_collision_contacts(work.self, s.contact.k_n, adj_inter / (s.F_ref * f), F, M);
}

double grasp_loss(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* base, const double* q,
                  HandWork& w) {
  return grasp_metric(h, g, s.contact, s.sim, base, q, nullptr, w) / s.v_ref;
}

void adj_grasp_loss(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* base, const double* q,
                    double adj_grasp, double* adj_base, double* adj_q, HandWork& w) {
  if (adj_grasp != 0) adj_grasp_metric(h, g, s.contact, s.sim, base, q, adj_base, adj_q, adj_grasp / s.v_ref, w);
}

}  // namespace graspd
