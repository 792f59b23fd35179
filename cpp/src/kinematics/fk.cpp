#include "kinematics/fk.hpp"

namespace graspd {

void fk_link_poses(const HandModel& h, const double* base, const double* q, Pose* poses) {
  poses[0].R = quat_to_matrix(base + 3);
  poses[0].p = Vec3(base[0], base[1], base[2]);
  for (int l = 1; l < h.num_links(); ++l) {
    const HandJoint& j = h.joints[l - 1];
    const Pose& parent = poses[h.link_parent[l]];
    Pose local = j.origin;
    const double theta = h.joint_value(l, q);
    switch (j.type) {
      case UrdfJoint::Revolute:
      case UrdfJoint::Continuous: local.R = local.R * axis_angle_matrix(j.axis, theta); break;
      case UrdfJoint::Prismatic: local.p = local.p + local.R * (j.axis * theta); break;
      case UrdfJoint::Fixed: break;
    }
    poses[l] = parent * local;
  }
}

std::vector<Pose> rest_link_poses(const HandModel& h) {
  std::vector<double> q(size_t(h.num_dofs()));
  for (int d = 0; d < h.num_dofs(); ++d) q[size_t(d)] = h.dof_mid(d);
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  std::vector<Pose> poses(size_t(h.num_links()));
  fk_link_poses(h, base, q.data(), poses.data());
  return poses;
}

void adj_fk_link_poses(const HandModel& h, const double* base, const double* q, const Pose* poses,
                       Vec3* F, Vec3* M, double* adj_base, double* adj_q) {
  (void)q;
  for (int l = h.num_links() - 1; l >= 1; --l) {
    const HandJoint& j = h.joints[l - 1];
    if (j.dof >= 0) {
      const Vec3 a = poses[l].R * j.axis;  // joint axis in the object frame
      double g = 0;
      if (j.type == UrdfJoint::Prismatic) g = a.dot(F[l]);
      else g = a.dot(M[l] - poses[l].p.cross(F[l]));
      adj_q[j.dof] += j.multiplier * g;
    }
    const int p = h.link_parent[l];
    F[p] += F[l];
    M[p] += M[l];
  }
  adj_base[0] += F[0].x();
  adj_base[1] += F[0].y();
  adj_base[2] += F[0].z();
  const Vec3 omega = M[0] - poses[0].p.cross(F[0]);
  adj_quat_to_matrix(base + 3, adj_base + 3, omega);
}

}  // namespace graspd
