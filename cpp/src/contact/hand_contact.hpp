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
// Adjoint of hand_self_collision_contacts (and object_in_hand_contacts: a contact with a = -1
// moves only link b): the spatial adjoints F, M (nl) += those of adj_energy * energy, from the
// contacts kept.
void adj_hand_self_collision_contacts(const std::vector<SelfContact>& contacts, double k_n, double adj_energy,
                                      Vec3* F, Vec3* M);

// Object surface points inside the hand (docs/method.md#heuristic-losses): points o of the
// object (object frame, fixed) deeper than `margin` inside a link's SDF, d = phi_l(R_l^T (o -
// p_l)) + margin < 0, energy sum (k_n d)^2 / 2 [N^2] over every link with an SDF. They catch
// what the hand's points cannot: a part of the object inside a link whose surface crosses the
// object's only where it is thin. Points are kept in chunks of neighbours (Morton order) with
// bounding spheres, so a link skips the chunks its geometry sphere cannot reach (exact).
struct ObjectPoints {
  static constexpr int kChunk = 32;
  std::vector<Vec3> points;         // (n) [m] object frame, chunk by chunk
  std::vector<Vec3> chunk_center;   // (ceil(n / kChunk)) [m]
  std::vector<double> chunk_radius; // [m]
  double margin = 0;                // [m] depth inside a link that costs nothing (contact)
  bool empty() const { return points.empty(); }
};
// Sorts pts into Morton order over their box and builds the chunks.
ObjectPoints make_object_points(std::vector<Vec3> pts, double margin);
// Appends a contact (a = -1: the object; b: the link; x = o) per point inside, to contacts when
// not null (not cleared: synthesis appends them to the self-collision ones); returns the energy.
double object_in_hand_contacts(const HandModel& h, double k_n, const ObjectPoints& obj, const Pose* poses,
                               std::vector<SelfContact>* contacts);

// Self-collision energy sum (k_n min(phi_b - m, 0))^2 / 2 [N^2] over the model's pairs.
double hand_self_collision(const HandModel& h, double k_n, const double* base, const double* q, HandWork& w);
void adj_hand_self_collision(const HandModel& h, double k_n, const double* base, const double* q,
                             double* adj_base, double* adj_q, double adj_energy, HandWork& w);

}  // namespace graspd
