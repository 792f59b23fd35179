#include "contact/grasp_metric.hpp"

#include <cmath>

#include "contact/euler_step.hpp"

namespace graspd {
namespace {

// Twist about the object origin for hand_contact: v(x) = v_com + w x (x - com).
void origin_twist(const SimParams& S, int m, double tw[6]) {
  const double* u = S.initial.data() + 6 * m;
  const Vec3 v(u[0], u[1], u[2]), om(u[3], u[4], u[5]);
  const Vec3 vo = v - om.cross(S.com);
  for (int k = 0; k < 3; ++k) {
    tw[k] = vo[k];
    tw[3 + k] = om[k];
  }
}

// The step of simulation m from the wrench about the origin (F, tau_o) [N, N m].
EulerStep step(const SimParams& S, const InertiaSolver& I, int m, const double wrench[6]) {
  const double* u = S.initial.data() + 6 * m;
  const Vec3 F(wrench[0], wrench[1], wrench[2]), tau_o(wrench[3], wrench[4], wrench[5]);
  const Vec3 tau = tau_o - S.com.cross(F);  // torque about the centre of mass
  return euler_step(S.dt, S.mass, S.gravity, I, Vec3(u[0], u[1], u[2]), Vec3(u[3], u[4], u[5]), F, tau);
}

}  // namespace

double grasp_metric(const HandModel& h, const SdfGrid& g, const ContactParams& P, const SimParams& S,
                    const double* base, const double* q, double* per_sim, HandWork& w) {
  const int M = S.num_sims();
  const InertiaSolver I(S.inertia);
  double sum = 0;
  for (int m = 0; m < M; ++m) {
    double tw[6], wrench[6];
    origin_twist(S, m, tw);
    hand_contact(h, g, P, base, q, tw, nullptr, wrench, nullptr, w);
    const double L = object_speed(S.length, step(S, I, m, wrench));
    if (per_sim) per_sim[m] = L;
    sum += L;
  }
  return M ? sum / M : 0.0;
}

void adj_grasp_metric(const HandModel& h, const SdfGrid& g, const ContactParams& P, const SimParams& S,
                      const double* base, const double* q, double* adj_base, double* adj_q, double adj_L,
                      HandWork& w) {
  const int M = S.num_sims();
  const InertiaSolver I(S.inertia);
  for (int m = 0; m < M; ++m) {
    double tw[6], wrench[6];
    origin_twist(S, m, tw);
    hand_contact(h, g, P, base, q, tw, nullptr, wrench, nullptr, w);
    const EulerStep s = step(S, I, m, wrench);
    const double speed = object_speed(S.length, s);
    if (!(speed > 0)) continue;  // at rest: the norm has no gradient
    Vec3 gv1 = Vec3::Zero(), gw1 = Vec3::Zero(), gF = Vec3::Zero(), gtau = Vec3::Zero();
    adj_object_speed(S.length, s, speed, adj_L / M, gv1, gw1);
    adj_euler_step(S.dt, S.mass, I, gv1, gw1, gF, gtau);
    gF += S.com.cross(gtau);  // tau = tau_o - com x F
    const double adj_wrench[6] = {gF.x(), gF.y(), gF.z(), gtau.x(), gtau.y(), gtau.z()};
    adj_hand_contact(h, g, P, base, q, tw, adj_base, adj_q, nullptr, adj_wrench, nullptr, w);
  }
}

}  // namespace graspd
