// The fused hand -> contact pipeline (FK of contact points, SDF query, forces,
// wrench) and hand self-collision, forward and adjoint, for one configuration.
// Batching over configurations happens in capi/ with OpenMP.
#pragma once
#include <vector>

#include "contact/contact.hpp"
#include "kinematics/fk.hpp"

namespace graspd {

// Scratch reused across calls by one thread (one per thread, never shared).
struct HandWork {
  std::vector<Pose> poses;
  std::vector<Vec3> F, M;
  void resize(int nl) {
    poses.resize(nl);
    F.assign(nl, Vec3::Zero());
    M.assign(nl, Vec3::Zero());
  }
};

// base (7), q (nd), twist (6 or null): object (v, w) about the origin.
// forces (np x 3), wrench (6), phi (np): each may be null.
void hand_contact(const HandModel& h, const SdfGrid& g, const ContactParams& P, const double* base,
                  const double* q, const double* twist, double* forces, double* wrench, double* phi,
                  HandWork& w);
// adj_base: (7) +=, adj_q: (nd) +=, from adj_forces: (np x 3, or null) and adj_wrench
// (6, or null); forces_out (np x 3) gets the forward forces when not null.
void adj_hand_contact(const HandModel& h, const SdfGrid& g, const ContactParams& P, const double* base,
                      const double* q, const double* twist, double* adj_base, double* adj_q,
                      const double* adj_forces, const double* adj_wrench, double* forces_out,
                      HandWork& w);

// Self-collision from posed links: the points of a closer than the margin m =
// h.self_collision_margin to link b (d = phi_b - m < 0), with the gradient of b's SDF in the
// object frame. Returns the energy; contacts may be null.
struct SelfContact {
  int a, b;
  double d;        // [m] signed distance in b minus the margin (< 0)
  Vec3 x;          // [m] point, object frame
  Vec3 grad_world; // R_b grad phi_b(y)
};
// world (optional): the points already in the object frame, {x, y, z} arrays (np each),
// as poses[point_link[i]].apply(point_local[i]) gives them.
double hand_self_collision_contacts(const HandModel& h, double k_n, const Pose* poses,
                                    std::vector<SelfContact>* contacts, const double* const* world = nullptr);
// Adjoint of hand_self_collision_contacts: the spatial adjoints F, M (nl) += those of
// adj_energy * energy, from the contacts it kept.
void adj_hand_self_collision_contacts(const std::vector<SelfContact>& contacts, double k_n, double adj_energy,
                                      Vec3* F, Vec3* M);

// Self-collision energy sum (k_n min(phi_b - m, 0))^2 / 2 [N^2] over the model's pairs.
double hand_self_collision(const HandModel& h, double k_n, const double* base, const double* q, HandWork& w);
void adj_hand_self_collision(const HandModel& h, double k_n, const double* base, const double* q,
                             double* adj_base, double* adj_q, double adj_energy, HandWork& w);

}  // namespace graspd
