// One semi-implicit Euler step of the free object (paper eqs. 1-2) and the speed norm of its
// result, forward and adjoint side by side: the one step of both the simulation metric
// (contact/grasp_metric.cpp) and the relaxed task loss (synth/energy_relaxed.cpp).
#pragma once
#include <Eigen/Cholesky>
#include <cmath>

#include "common/math.hpp"

namespace graspd {

// The inertia about the centre of mass [kg m^2], factored once (LDLT: it is symmetric
// positive definite) for the solves I^-1 t of the steps.
using InertiaSolver = Eigen::LDLT<Mat3>;

struct EulerStep {
  Vec3 v1, w1;  // final linear velocity at the centre of mass [m/s] and angular velocity [rad/s]
};

// From the initial (v [m/s] at the centre of mass, w [rad/s]) under the net force F [N] and the
// torque T about the centre of mass [N m]:  v1 = v + dt (F / mass + gravity),  w1 = w + dt I^-1 T.
// I^-1 T is the LDLT solve (backward stable; not an explicit inverse).
inline EulerStep euler_step(double dt, double mass, const Vec3& gravity, const InertiaSolver& I, const Vec3& v,
                            const Vec3& w, const Vec3& F, const Vec3& T) {
  EulerStep s;
  s.v1 = v + dt * (F / mass + gravity);
  s.w1 = w + dt * I.solve(T);
  return s;
}

// adj_F += dt / mass adj_v1, adj_T += dt I^-1 adj_w1 (I is symmetric); the initial velocity's
// adjoints are adj_v1, adj_w1 themselves (not needed: the initial velocities are constants).
inline void adj_euler_step(double dt, double mass, const InertiaSolver& I, const Vec3& adj_v1, const Vec3& adj_w1,
                           Vec3& adj_F, Vec3& adj_T) {
  adj_F += (dt / mass) * adj_v1;
  adj_T += dt * I.solve(adj_w1);
}

// speed = sqrt(|v1|^2 + length^2 |w1|^2) [m/s] (length [m]: SimParams::length).
inline double object_speed(double length, const EulerStep& s) {
  return std::sqrt(s.v1.squaredNorm() + length * length * s.w1.squaredNorm());
}

// adj_v1, adj_w1 += adj_speed d speed/d(v1, w1), given speed = object_speed(length, s); none at
// speed = 0 (the norm has no gradient there).
inline void adj_object_speed(double length, const EulerStep& s, double speed, double adj_speed, Vec3& adj_v1,
                             Vec3& adj_w1) {
  if (!(speed > 0)) return;
  adj_v1 += adj_speed * s.v1 / speed;
  adj_w1 += adj_speed * length * length * s.w1 / speed;
}

}  // namespace graspd
