// Small rotation and vector helpers shared by kinematics and contact code.
// Quaternions are stored (x, y, z, w) everywhere at the API, Hamilton convention.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace graspd {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Rigid transform x_world = R * x_local + p.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Pose operator*(const Pose& o) const { return Pose{R * o.R, R * o.p + p}; }
  Vec3 apply(const Vec3& x) const { return R * x + p; }
  Pose inverse() const { return Pose{R.transpose(), -(R.transpose() * p)}; }
};

// URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll).
inline Mat3 rpy_to_matrix(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

// Rotation of angle theta about unit axis a (Rodrigues).
inline Mat3 axis_angle_matrix(const Vec3& a, double theta) {
  return Eigen::AngleAxisd(theta, a).toRotationMatrix();
}

// Rotation matrix of the *normalised* quaternion qn = q / |q|, q = (x, y, z, w).
// The base orientation of the hand is parameterised by an unnormalised
// quaternion: smooth everywhere except q = 0, no gimbal lock, and gradient
// descent may move it freely (the adjoint projects onto the tangent space).
inline Mat3 quat_to_matrix(const double q[4]) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  Eigen::Quaterniond e(q[3] / n, q[0] / n, q[1] / n, q[2] / n);
  return e.toRotationMatrix();
}

// Adjoint of quat_to_matrix for a world-frame angular adjoint:
// given g = dL/d(omega), where dR = [omega]_x R, accumulate dL/dq into adj_q.
inline void adj_quat_to_matrix(const double q[4], double adj_q[4], const Vec3& g) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const Vec3 v(q[0] / n, q[1] / n, q[2] / n);
  const double w = q[3] / n;
  // omega = 2 (w dv - dw v + v x dv)  =>  dL/dv = 2 (w g - v x g), dL/dw = -2 v.g
  const Vec3 gv = 2.0 * (w * g - v.cross(g));
  const double gw = -2.0 * v.dot(g);
  // Project through qn = q / |q|: dL/dq = (I - qn qn^T) dL/dqn / |q|.
  const double dot = gv.x() * v.x() + gv.y() * v.y() + gv.z() * v.z() + gw * w;
  adj_q[0] += (gv.x() - dot * v.x()) / n;
  adj_q[1] += (gv.y() - dot * v.y()) / n;
  adj_q[2] += (gv.z() - dot * v.z()) / n;
  adj_q[3] += (gw - dot * w) / n;
}

// R turned by the rotation vector w about the object (world) axes: exp([w]_x) R. The
// angular form in which the adjoints of rotations flow (dR = [w]_x R at w = 0).
inline Mat3 rotate_world(const Vec3& w, const Mat3& R) {
  const double t = w.norm();
  return t > 0 ? Mat3(axis_angle_matrix(w / t, t) * R) : R;
}
// Adjoint of rotate_world at w = 0: the world-frame angular adjoint m = dL/dw of a matrix
// adjoint G = dL/dR, the axial vector with <G, [w]_x R> = w . m (Frobenius product).
inline Vec3 adj_rotate_world(const Mat3& R, const Mat3& G) {
  const Mat3 A = R * G.transpose();
  return Vec3(A(1, 2) - A(2, 1), A(2, 0) - A(0, 2), A(0, 1) - A(1, 0));
}

inline Vec3 load3(const double* p) { return Vec3(p[0], p[1], p[2]); }
inline void store3(double* p, const Vec3& v) {
  p[0] = v[0];
  p[1] = v[1];
  p[2] = v[2];
}

inline bool all_finite(const double* x, long long n) {
  for (long long i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace graspd
