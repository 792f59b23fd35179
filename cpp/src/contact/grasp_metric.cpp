#include "contact/grasp_metric.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace graspd {
namespace {

struct Step {
  Vec3 v1, w1;   // final linear (at com) and angular velocity
  double speed;  // sqrt(|v1|^2 + length^2 |w1|^2)
};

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

Step step(const SimParams& S, int m, const double wrench[6]) {
  const double* u = S.initial.data() + 6 * m;
  const Vec3 F(wrench[0], wrench[1], wrench[2]), tau_o(wrench[3], wrench[4], wrench[5]);
  const Vec3 tau = tau_o - S.com.cross(F);  // torque about the centre of mass
  Step s;
  s.v1 = Vec3(u[0], u[1], u[2]) + S.dt * (F / S.mass + S.gravity);
  s.w1 = Vec3(u[3], u[4], u[5]) + S.dt * S.inertia.ldlt().solve(tau);
  s.speed = std::sqrt(s.v1.squaredNorm() + S.length * S.length * s.w1.squaredNorm());
  return s;
}

}  // namespace

double grasp_metric(const HandModel& h, const SdfGrid& g, const ContactParams& P, const SimParams& S,
                    const double* base, const double* q, double* per_sim, HandWork& w) {
  const int M = S.num_sims();
  double sum = 0;
  for (int m = 0; m < M; ++m) {
    double tw[6], wrench[6];
    origin_twist(S, m, tw);
    hand_contact(h, g, P, base, q, tw, nullptr, wrench, nullptr, w);
    const double L = step(S, m, wrench).speed;
    if (per_sim) per_sim[m] = L;
    sum += L;
  }
  return M ? sum / M : 0.0;
}

void adj_grasp_metric(const HandModel& h, const SdfGrid& g, const ContactParams& P, const SimParams& S,
                      const double* base, const double* q, double* adj_base, double* adj_q, double adj_L,
                      HandWork& w) {
  const int M = S.num_sims();
  for (int m = 0; m < M; ++m) {
    double tw[6], wrench[6];
    origin_twist(S, m, tw);
    hand_contact(h, g, P, base, q, tw, nullptr, wrench, nullptr, w);
    const Step s = step(S, m, wrench);
    if (!(s.speed > 0)) continue;  // at rest: the norm has no gradient
    const double gL = adj_L / M;
    const Vec3 gv1 = gL * s.v1 / s.speed;
    const Vec3 gw1 = gL * S.length * S.length * s.w1 / s.speed;
    const Vec3 gtau = S.dt * S.inertia.ldlt().solve(gw1);  // inertia is symmetric
    const Vec3 gF = S.dt / S.mass * gv1 + S.com.cross(gtau);  // tau = tau_o - com x F
    const double adj_wrench[6] = {gF.x(), gF.y(), gF.z(), gtau.x(), gtau.y(), gtau.z()};
    adj_hand_contact(h, g, P, base, q, tw, adj_base, adj_q, nullptr, adj_wrench, nullptr, w);
  }
}

}  // namespace graspd
