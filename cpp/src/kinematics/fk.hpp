// Forward kinematics of a HandModel and its reverse-mode adjoint.
//
// Adjoints flow through per-link *spatial adjoints* in the object frame:
//   F[l] = dL/dp_l                      (force-like, 3)
//   M[l] = m_l + p_l x F[l]             (moment about the object origin, 3)
// where m_l is the axial vector of dL/dR_l (dR = [w]x R). Point, normal and pose
// adjoints are first turned into (F, M) per link, then one backward sweep over the
// tree gives dL/dq and dL/dbase: a revolute joint with world axis a through o gets
// a . (M_sub - o x F_sub), a prismatic one a . F_sub.
#pragma once
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

// base (7): position + quaternion (x, y, z, w), q (nd) -> poses (nl).
void fk_link_poses(const HandModel& h, const double* base, const double* q, Pose* poses);

// Link poses (nl) at the rest pose: base at the identity, every dof at HandModel::dof_mid.
std::vector<Pose> rest_link_poses(const HandModel& h);

// Consumes F, M (nl each; overwritten with subtree sums) and accumulates into
// adj_base: (7) and adj_q: (nd).
void adj_fk_link_poses(const HandModel& h, const double* base, const double* q, const Pose* poses,
                       Vec3* F, Vec3* M, double* adj_base, double* adj_q);

// A point attached to a link of pose T, at local position x_local: its position in the
// object frame, and its adjoint: the spatial adjoint contributions F += g, M += x x g of
// the point's world adjoint g at its world position x (= link_point(T, x_local)).
inline Vec3 link_point(const Pose& T, const Vec3& x_local) { return T.apply(x_local); }
inline void adj_link_point(const Vec3& x, const Vec3& g, Vec3& F, Vec3& M) {
  F += g;
  M += x.cross(g);
}
// A direction attached to a link (a normal): n = T.R n_local, and its adjoint M += n x gn
// for the world adjoint gn of n (= link_direction(T, n_local)).
inline Vec3 link_direction(const Pose& T, const Vec3& n_local) { return T.R * n_local; }
inline void adj_link_direction(const Vec3& n, const Vec3& gn, Vec3& M) { M += n.cross(gn); }

}  // namespace graspd
