// C ABI of hand forward kinematics, batched over configurations: link poses and contact
// points in the object frame, each with its adjoint.
#include "capi/capi_internal.hpp"
#include "kinematics/fk.hpp"

using namespace graspd::capi;

extern "C" {

graspd_status graspd_hand_link_poses(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                     double* poses, int64_t poses_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const int64_t nl = h.num_links();
    const HandBatch call = hand_batch(hand, B, base, q, {{poses, "poses", true, nl * 16, poses_capacity, "num_links x 16"}});
    if (B == 0) return;
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, call.base_of(b), call.q_of(b), w.poses.data());
      for (int l = 0; l < nl; ++l) {
        double* T = poses + (b * nl + l) * 16;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) T[4 * r + c] = w.poses[l].R(r, c);
          T[4 * r + 3] = w.poses[l].p[r];
        }
        T[12] = T[13] = T[14] = 0;
        T[15] = 1;
      }
    });
  });
}

graspd_status graspd_hand_link_poses_adj(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                         double* adj_base, double* adj_q, const double* adj_poses) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const HandBatch call = hand_batch(hand, B, base, q,
                                      {{adj_base, "adj_base", true}, {adj_q, "adj_q", h.num_dofs() > 0},
                                       {adj_poses, "adj_poses", true}});
    if (B == 0) return;
    const int nl = h.num_links(), nd = h.num_dofs();
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, call.base_of(b), call.q_of(b), w.poses.data());
      for (int l = 0; l < nl; ++l) {
        const double* G = adj_poses + (b * nl + l) * 16;
        graspd::Mat3 GR;
        graspd::Vec3 Gp;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) GR(r, c) = G[4 * r + c];
          Gp[r] = G[4 * r + 3];
        }
        w.F[l] = Gp;
        w.M[l] = graspd::adj_rotate_world(w.poses[l].R, GR) + w.poses[l].p.cross(Gp);
      }
      graspd::adj_fk_link_poses(h, call.base_of(b), call.q_of(b), w.poses.data(), w.F.data(), w.M.data(),
                                adj_base + 7 * b, adj_q ? adj_q + nd * b : nullptr);
    });
  });
}

graspd_status graspd_hand_points_world(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                       double* points, int64_t points_capacity, double* normals,
                                       int64_t normals_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const int64_t np = h.num_points();
    const HandBatch call = hand_batch(hand, B, base, q,
                                      {{points, "points", true, 3 * np, points_capacity, "num_points x 3"},
                                       {normals, "normals", false, 3 * np, normals_capacity, "num_points x 3"}});
    if (B == 0) return;
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, call.base_of(b), call.q_of(b), w.poses.data());
      for (int i = 0; i < np; ++i) {
        const graspd::Pose& T = w.poses[h.point_link[i]];
        graspd::store3(points + 3 * (b * np + i), T.apply(h.point_local[i]));
        if (normals) graspd::store3(normals + 3 * (b * np + i), T.R * h.point_normal[i]);
      }
    });
  });
}

graspd_status graspd_hand_points_world_adj(const graspd_hand* hand, int64_t B, const double* base, const double* q,
                                           double* adj_base, double* adj_q, const double* adj_points,
                                           const double* adj_normals) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const HandBatch call = hand_batch(hand, B, base, q,
                                      {{adj_base, "adj_base", true}, {adj_q, "adj_q", h.num_dofs() > 0},
                                       {adj_points, "adj_points", true}});
    if (B == 0) return;
    const int np = h.num_points(), nd = h.num_dofs();
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::fk_link_poses(h, call.base_of(b), call.q_of(b), w.poses.data());
      for (int l = 0; l < h.num_links(); ++l) w.F[l] = w.M[l] = graspd::Vec3::Zero();
      for (int i = 0; i < np; ++i) {
        const int l = h.point_link[i];
        const graspd::Pose& T = w.poses[l];
        const graspd::Vec3 x = T.apply(h.point_local[i]);
        graspd::adj_link_point(x, graspd::load3(adj_points + 3 * (b * np + i)), w.F[l], w.M[l]);
        if (adj_normals)
          graspd::adj_link_direction(T.R * h.point_normal[i], graspd::load3(adj_normals + 3 * (b * np + i)), w.M[l]);
      }
      graspd::adj_fk_link_poses(h, call.base_of(b), call.q_of(b), w.poses.data(), w.F.data(), w.M.data(),
                                adj_base + 7 * b, adj_q ? adj_q + nd * b : nullptr);
    });
  });
}

}  // extern "C"
