#include "contact/hand_contact.hpp"

#include "contact/contact_block.hpp"
#include "contact/point_block.hpp"

#include <algorithm>

#include "kinematics/contact_points.hpp"
#include "kinematics/self_collision.hpp"

namespace graspd {

// Points are processed link by link in blocks (contact/point_block.hpp) by the kernels of
// contact/contact_block.hpp: the math of contact.hpp's per-point functions, in lanes.

namespace {
ContactConsts contact_consts(const ContactParams& P, const double* twist, const double* adj_wrench) {
  ContactConsts c{};
  c.r = P.r, c.k_n = P.k_n, c.k_f = P.k_f, c.mu = P.mu, c.leak = P.alpha * P.k_n;
  for (int k = 0; k < 3; ++k) {
    c.v0[k] = twist ? twist[k] : 0.0;
    c.om[k] = twist ? twist[3 + k] : 0.0;
    c.aF[k] = adj_wrench ? adj_wrench[k] : 0.0;
    c.aT[k] = adj_wrench ? adj_wrench[3 + k] : 0.0;
  }
  return c;
}
}  // namespace

void hand_contact(const HandModel& h, const SdfGrid& g, const ContactParams& P, const double* base,
                  const double* q, const double* twist, double* forces, double* wrench, double* phi,
                  HandWork& w) {
  w.resize(h.num_links());
  fk_link_poses(h, base, q, w.poses.data());
  const ContactConsts c = contact_consts(P, twist, nullptr);
  double F[3] = {0, 0, 0}, M[3] = {0, 0, 0};
  for_each_point_block(h, g, w.poses.data(), false, [&](int, int i0, const PointBlock& b) {
    contact_block(c, b.points(), forces ? forces + 3 * i0 : nullptr, phi ? phi + i0 : nullptr, F, M);
  });
  if (wrench) {
    for (int k = 0; k < 3; ++k) wrench[k] = F[k], wrench[3 + k] = M[k];
  }
}

void adj_hand_contact(const HandModel& h, const SdfGrid& g, const ContactParams& P, const double* base,
                      const double* q, const double* twist, double* adj_base, double* adj_q,
                      const double* adj_forces, const double* adj_wrench, double* forces_out,
                      HandWork& w) {
  w.resize(h.num_links());
  fk_link_poses(h, base, q, w.poses.data());
  const ContactConsts c = contact_consts(P, twist, adj_wrench);
  for (int l = 0; l < h.num_links(); ++l) w.F[l] = w.M[l] = Vec3::Zero();
  for_each_point_block(h, g, w.poses.data(), true, [&](int l, int i0, PointBlock& b) {
    double F[3] = {0, 0, 0}, M[3] = {0, 0, 0};
    adj_contact_block(c, b.points(), adj_forces ? adj_forces + 3 * i0 : nullptr,
                          forces_out ? forces_out + 3 * i0 : nullptr, F, M);
    w.F[l] += Vec3(F[0], F[1], F[2]);
    w.M[l] += Vec3(M[0], M[1], M[2]);
  });
  adj_fk_link_poses(h, base, q, w.poses.data(), w.F.data(), w.M.data(), adj_base, adj_q);
}

namespace {
// Points of link a in the frame of link b: y = R_b^T (x - p_b). Pairs whose bounding
// spheres (b's enlarged by the margin) are apart, and points outside b's enlarged sphere,
// cannot be within the margin of b: skipped (exact).
// world: the points in the object frame ({x, y, z}, np each); computed here when null.
template <typename Visit>
void for_each_pair_point(const HandModel& h, const Pose* poses, const double* const* world, Visit visit) {
  std::vector<double> own;
  const double* xyz[3];
  if (!world) {
    const size_t np = size_t(h.num_points());
    own.resize(3 * np);
    for (size_t i = 0; i < np; ++i) {
      const Vec3 x = poses[h.point_link[i]].apply(h.point_local[i]);
      own[i] = x.x(), own[np + i] = x.y(), own[2 * np + i] = x.z();
    }
    xyz[0] = own.data(), xyz[1] = own.data() + np, xyz[2] = own.data() + 2 * np;
    world = xyz;
  }
  const double *wx = world[0], *wy = world[1], *wz = world[2];
  std::vector<Vec3> chunk_world(h.chunk_center.size());  // chunk centres, object frame, once per link
  std::vector<char> link_done(size_t(h.num_links()), 0);
  for (const auto& pr : h.collision_pairs) {
    const int a = pr.first, b = pr.second;
    const SdfGrid& g = *h.link_sdf[b];
    const Pose& Ta = poses[a];
    const Pose& Tb = poses[b];
    const Vec3 ca = Ta.apply(h.point_sphere_center[a]), cb = Tb.apply(h.geom_sphere_center[b]);
    const double rb = h.geom_sphere_radius[b] + h.self_collision_margin;
    if ((ca - cb).norm() > h.point_sphere_radius[a] + rb) continue;
    const Mat3 RbT = Tb.R.transpose();
    if (!link_done[a]) {
      for (int c = h.link_chunk_begin[a]; c < h.link_chunk_begin[a + 1]; ++c) chunk_world[c] = Ta.apply(h.chunk_center[c]);
      link_done[a] = 1;
    }
    for (int c = h.link_chunk_begin[a]; c < h.link_chunk_begin[a + 1]; ++c) {  // chunks apart from b's sphere: skipped
      const double rc = h.chunk_radius[c] + rb;
      if ((chunk_world[c] - cb).squaredNorm() > rc * rc) continue;
      for (int i = h.chunk_begin[c]; i < h.chunk_begin[c + 1]; ++i) {
        const double dx = wx[i] - cb.x(), dy = wy[i] - cb.y(), dz = wz[i] - cb.z();
        if (dx * dx + dy * dy + dz * dz > rb * rb) continue;
        const Vec3 x(wx[i], wy[i], wz[i]);
        visit(a, b, g, x, RbT * (x - Tb.p), Tb);
      }
    }
  }
}
}  // namespace

double hand_self_collision_contacts(const HandModel& h, double k_n, const Pose* poses,
                                    std::vector<SelfContact>* contacts, const double* const* world) {
  if (contacts) contacts->clear();
  double e = 0;
  for_each_pair_point(h, poses, world, [&](int a, int b, const SdfGrid& g, const Vec3& x, const Vec3& y, const Pose& Tb) {
    Vec3 gr;
    const double d = sdf_eval(g, y, gr, nullptr) - h.self_collision_margin;
    if (d >= 0) return;
    e += 0.5 * (k_n * d) * (k_n * d);
    if (contacts) contacts->push_back(SelfContact{a, b, d, x, Tb.R * gr});
  });
  return e;
}

void adj_hand_self_collision_contacts(const std::vector<SelfContact>& contacts, double k_n, double adj_energy,
                                      Vec3* F, Vec3* M) {
  // dE/dx (world) = adj_energy k_n^2 d R_b grad_b(y); moving link b by (dp, dw) moves y
  // as if x moved by -(dp + dw x (x - p_b)).
  for (const SelfContact& c : contacts) {
    const Vec3 gx = (adj_energy * k_n * k_n * c.d) * c.grad_world;
    if (c.a >= 0) {  // (a = -1: an object point, fixed in the object frame)
      F[c.a] += gx;
      M[c.a] += c.x.cross(gx);
    }
    F[c.b] -= gx;
    M[c.b] -= c.x.cross(gx);
  }
}

ObjectPoints make_object_points(std::vector<Vec3> pts, double margin) {
  ObjectPoints o;
  o.margin = margin;
  if (pts.empty()) return o;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double ext = std::max((hi - lo).maxCoeff(), 1e-12);
  std::vector<std::pair<uint64_t, size_t>> order(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) order[i] = {morton_code(pts[i], lo, ext), i};
  std::sort(order.begin(), order.end());
  for (const auto& oi : order) o.points.push_back(pts[oi.second]);
  for (size_t c = 0; c < o.points.size(); c += ObjectPoints::kChunk) {
    const std::vector<Vec3> chunk(o.points.begin() + long(c),
                                  o.points.begin() + long(std::min(c + ObjectPoints::kChunk, o.points.size())));
    Vec3 cc;
    double r;
    bounding_sphere(chunk, cc, r);
    o.chunk_center.push_back(cc);
    o.chunk_radius.push_back(r);
  }
  return o;
}

double object_in_hand_contacts(const HandModel& h, double k_n, const ObjectPoints& obj, const Pose* poses,
                               std::vector<SelfContact>* contacts) {
  double e = 0;
  if (obj.empty()) return e;
  const size_t n = obj.points.size();
  for (int b = 0; b < h.num_links(); ++b) {
    if (!h.link_sdf[size_t(b)]) continue;
    const SdfGrid& g = *h.link_sdf[size_t(b)];
    const Pose& Tb = poses[b];
    const Mat3 RbT = Tb.R.transpose();
    // Only points inside the link's geometry sphere can be inside the link (phi_b >= 0 beyond it).
    const Vec3 cb = Tb.apply(h.geom_sphere_center[size_t(b)]);
    const double rb = h.geom_sphere_radius[size_t(b)];
    for (size_t c = 0; c < obj.chunk_center.size(); ++c) {
      const double rc = obj.chunk_radius[c] + rb;
      if ((obj.chunk_center[c] - cb).squaredNorm() > rc * rc) continue;
      for (size_t i = c * ObjectPoints::kChunk; i < std::min(n, (c + 1) * ObjectPoints::kChunk); ++i) {
        const Vec3& x = obj.points[i];
        if ((x - cb).squaredNorm() > rb * rb) continue;
        Vec3 gr;
        const double d = sdf_eval(g, RbT * (x - Tb.p), gr, nullptr) + obj.margin;
        if (d >= 0) continue;
        e += 0.5 * (k_n * d) * (k_n * d);
        if (contacts) contacts->push_back(SelfContact{-1, b, d, x, Tb.R * gr});
      }
    }
  }
  return e;
}

double hand_self_collision(const HandModel& h, double k_n, const double* base, const double* q, HandWork& w) {
  w.resize(h.num_links());
  fk_link_poses(h, base, q, w.poses.data());
  return hand_self_collision_contacts(h, k_n, w.poses.data(), nullptr);
}

void adj_hand_self_collision(const HandModel& h, double k_n, const double* base, const double* q,
                             double* adj_base, double* adj_q, double adj_energy, HandWork& w) {
  w.resize(h.num_links());
  fk_link_poses(h, base, q, w.poses.data());
  std::vector<SelfContact> contacts;
  hand_self_collision_contacts(h, k_n, w.poses.data(), &contacts);
  adj_hand_self_collision_contacts(contacts, k_n, adj_energy, w.F.data(), w.M.data());
  adj_fk_link_poses(h, base, q, w.poses.data(), w.F.data(), w.M.data(), adj_base, adj_q);
}

}  // namespace graspd
