// The loss terms of the synthesis objective (synth/energy.hpp, docs/method.md), each a
// forward function and its adjoint side by side; grasp_energy (synth/energy.cpp) composes
// them. Adjoints accumulate (+=) into the gradient or the per-link spatial adjoints F, M.
#pragma once
#include <vector>

#include "contact/euler_step.hpp"
#include "synth/energy.hpp"
#include "synth/relaxed_kernel.hpp"

namespace graspd {

// ---- range and limit (energy_terms.cpp) ----
// range = || q - mid ||_2 over the bounded joints [rad or m] (mid = HandModel::dof_mid); a
// joint with an unbounded side (a continuous joint) has no range to keep to the middle of
// and takes no range penalty.
double range_loss(const HandModel& h, const double* q);
// adj_q (nd) += adj_range d range/dq (none at range = 0).
void adj_range_loss(const HandModel& h, const double* q, double range, double adj_range, double* adj_q);

// limit = sum_j max(q_j - upper_j, 0) + max(lower_j - q_j, 0) [rad or m]
double limit_loss(const HandModel& h, const double* q);
void adj_limit_loss(const HandModel& h, const double* q, double adj_limit, double* adj_q);

// ---- self-collision and L_grasp (energy_terms.cpp) ----
// inter = sqrt(2 E) / F_ref, E = the self-collision energy of the posed hand plus that of the
// object points inside its links (s.object; contact/hand_contact.hpp) (work.hand.poses,
// the posed points world = {x, y, z} (np each)); keeps the contacts in work.self when
// keep_contacts, for the adjoint, and E in *energy.
double inter_loss(const HandModel& h, const EnergySetup& s, const double* const world[3], bool keep_contacts,
                  EnergyWork& work, double* energy);
// F, M (nl) += adj_inter d inter/d(link poses), from the kept contacts and energy E.
void adj_inter_loss(const EnergySetup& s, const EnergyWork& work, double energy, double adj_inter, Vec3* F, Vec3* M);

// grasp = L_grasp(base, q) / v_ref (contact/grasp_metric.hpp; real contact forces).
double grasp_loss(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* base, const double* q,
                  HandWork& w);
// adj_base (7), adj_q (nd) += adj_grasp d grasp/d(base, q); its own sweep through w's scratch.
void adj_grasp_loss(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* base, const double* q,
                    double adj_grasp, double* adj_base, double* adj_q, HandWork& w);

// ---- the relaxed task and physics-violation losses (energy_relaxed.cpp) ----
// Both read one pass of the relaxed kernel over the posed points (relaxed_contact); their
// adjoints fill the kernel's adjoint inputs, which adj_relaxed_contact takes back to the
// points, lambda and the links.
struct RelaxedState {
  struct Sim {
    Vec3 v, w;  // initial linear (at com) and angular velocity
  };
  // Simulations grouped by how friction enters: at rest (none), opposite pairs ((v, w) and
  // (-v, -w): one friction evaluation serves both, with opposite signs) and the rest.
  struct Group {
    int m, m2;  // m2 = -1: a single simulation
  };
  std::vector<Sim> sims;
  std::vector<Group> groups;
  RelaxedConsts kc;
  RelaxedPoints kp;
  RelaxedSums sums;
  std::vector<Vec3> F, T;       // (M) net force [N] and torque about com [N m] per simulation
  InertiaSolver inertia;        // the object's inertia, factored
  std::vector<EulerStep> step;  // (M) final velocities [m/s], [rad/s]
  std::vector<double> speed;    // (M) sqrt(|v1|^2 + length^2 |w1|^2) [m/s]
};

std::vector<RelaxedState::Sim> relaxed_sims(const SimParams& S);
std::vector<RelaxedState::Group> group_sims(const std::vector<RelaxedState::Sim>& sims);

// The points' SDF samples (with second-derivative fields when for_adjoint; kept in pts for
// the adjoint) and the kernel's sums, for the prescribed forces lam (np) [N].
void relaxed_contact(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const double* lam, bool for_adjoint,
                     Simd simd, EnergyPoints& pts, RelaxedState& st);
// adj_lam (np) = the kernel's dL/dlambda; F, M (nl) += the points' dL/dx as link spatial adjoints.
void adj_relaxed_contact(const HandModel& h, const RelaxedState& st, const RelaxedAdjoint& a, Simd simd,
                         EnergyPoints& pts, double* adj_lam, Vec3* F, Vec3* M);

// task = mean_m |final object velocity of simulation m| / v_ref, one semi-implicit Euler step
// each under the prescribed forces and friction (contact/euler_step.hpp; fills st.F, T,
// inertia, step, speed).
double task_loss(const EnergySetup& s, RelaxedState& st);
// a.SA, SB, gA, gB += the adjoints of the net forces, torques and group frictions.
void adj_task_loss(const EnergySetup& s, const RelaxedState& st, double adj_task, RelaxedAdjoint& a);

// phys = || |f_n(q)| - lambda ||_2 / F_ref = sqrt(sums.S2)
double phys_loss(const RelaxedState& st);
// a.ge_scale += adj_phys / phys (none at phys = 0).
void adj_phys_loss(double phys, double adj_phys, RelaxedAdjoint& a);

}  // namespace graspd
