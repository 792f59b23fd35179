// The paper's simulation metric (sec. 3.4): the hand kinematic, the object dynamic; M
// simulations from different initial object velocities, one semi-implicit Euler step each
// (eqs. 1-2); L_grasp = mean final object speed. Forward and adjoint.
#pragma once
#include <vector>

#include "contact/hand_contact.hpp"

namespace graspd {

struct SimParams {
  double dt = 1e-5;                  // [s]
  double mass = 0.1;                 // [kg]
  Vec3 com = Vec3::Zero();           // [m] object frame
  Mat3 inertia = Mat3::Identity();   // [kg m^2] about com
  Vec3 gravity = Vec3::Zero();       // [m/s^2]
  double length = 0.05;              // [m] speed norm sqrt(|v|^2 + length^2 |w|^2)
  std::vector<double> initial;       // (M x 6): v_com [m/s], w [rad/s] per simulation
  int num_sims() const { return int(initial.size() / 6); }
};

// L_grasp for one configuration; per_sim (M) may be null.
double grasp_metric(const HandModel& h, const SdfGrid& g, const ContactParams& P, const SimParams& S,
                    const double* base, const double* q, double* per_sim, HandWork& w);
// adj_base: (7) +=, adj_q: (nd) += adj_L * dL_grasp/d(base, q) (leaky normal forces).
void adj_grasp_metric(const HandModel& h, const SdfGrid& g, const ContactParams& P, const SimParams& S,
                      const double* base, const double* q, double* adj_base, double* adj_q, double adj_L,
                      HandWork& w);

}  // namespace graspd
