// C ABI of contact: the contact model's parameters, per-point forces, wrenches, the fused
// hand -> contact pipeline and hand self-collision, each with its adjoint.
#include "capi/capi_internal.hpp"
#include "common/parallel.hpp"
#include "contact/hand_contact.hpp"
#include "contact/wrench.hpp"

using namespace graspd::capi;
using graspd::fail;

graspd::ContactParams graspd::to_params(const graspd_contact_params* p) {
  ContactParams out;
  if (!p) return out;
  const double v[5] = {p->k_n, p->k_f, p->mu, p->alpha, p->r};
  need_finite(v, 5, "contact params");
  if (p->k_n < 0 || p->k_f < 0 || p->mu < 0)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "contact params k_n, k_f and mu must be >= 0");
  if (p->alpha < 0 || p->alpha > 1) fail(GRASPD_ERR_INVALID_ARGUMENT, "alpha must be in [0, 1], got ", p->alpha);
  out.k_n = p->k_n;
  out.k_f = p->k_f;
  out.mu = p->mu;
  out.alpha = p->alpha;
  out.r = p->r;
  return out;
}

namespace {

// Per-point forces are cheap and even: static schedule, in parallel above 4096 points.
constexpr PointLoop kContactLoop{0, 4096};

// Checks of graspd_wrench(_adj) after n >= 0: points and forces (n x 3) when n > 0; the
// centre (3, NULL = origin).
graspd::Vec3 wrench_inputs(const double* points, const double* forces, int64_t n, const double* center) {
  if (n > 0) {
    need(points, "points");
    need(forces, "forces");
  }
  return center ? graspd::Vec3(center[0], center[1], center[2]) : graspd::Vec3::Zero();
}

}  // namespace

extern "C" {

void graspd_contact_params_default(graspd_contact_params* p) {
  if (!p) return;
  p->k_n = 1e6;
  p->k_f = 1e8;
  p->mu = 0.8;
  p->alpha = 0.1;
  p->r = 0;
}

graspd_status graspd_contact_forces(const graspd_sdf* sdf, const graspd_contact_params* params,
                                    const double* points, const double* velocities, int64_t n, double* forces,
                                    double* phi) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    const graspd::ContactParams P = graspd::to_params(params);
    const PointBatch call = point_batch(
        n, {{points, "points", 3, PointIn::kFinite}, {velocities, "velocities", 3, PointIn::kFiniteOrNull}},
        {{forces, "forces", true}, {phi, "phi", false}}, kContactLoop);
    if (n == 0) return;
    call.run([&](int64_t i) {
      const graspd::Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const graspd::Vec3 v = velocities ? graspd::Vec3(velocities[3 * i], velocities[3 * i + 1], velocities[3 * i + 2])
                                        : graspd::Vec3::Zero();
      double d;
      graspd::store3(forces + 3 * i, graspd::contact_force(g, P, x, v, &d));
      if (phi) phi[i] = d;
    });
  });
}

graspd_status graspd_contact_forces_adj(const graspd_sdf* sdf, const graspd_contact_params* params,
                                        const double* points, const double* velocities, int64_t n,
                                        double* adj_points, double* adj_velocities, const double* adj_forces) {
  return guard([&] {
    const graspd::SdfGrid& g = grid_of(sdf);
    const graspd::ContactParams P = graspd::to_params(params);
    const PointBatch call = point_batch(n,
                                        {{points, "points", 3, PointIn::kFinite},
                                         {velocities, "velocities", 3, PointIn::kFiniteOrNull},
                                         {adj_forces, "adj_forces", 3, PointIn::kRequired}},
                                        {{adj_points, "adj_points", false}, {adj_velocities, "adj_velocities", false}},
                                        kContactLoop);
    if (n == 0) return;
    call.run([&](int64_t i) {
      const graspd::Vec3 x(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const graspd::Vec3 v = velocities ? graspd::Vec3(velocities[3 * i], velocities[3 * i + 1], velocities[3 * i + 2])
                                        : graspd::Vec3::Zero();
      graspd::Vec3 ax = graspd::Vec3::Zero(), av = graspd::Vec3::Zero();
      graspd::adj_contact_force(g, P, x, v, ax, &av, graspd::load3(adj_forces + 3 * i));
      if (adj_points)
        for (int k = 0; k < 3; ++k) adj_points[3 * i + k] += ax[k];
      if (adj_velocities)
        for (int k = 0; k < 3; ++k) adj_velocities[3 * i + k] += av[k];
    });
  });
}

graspd_status graspd_wrench(const double* points, const double* forces, int64_t n, const double* center,
                            double* wrench) {
  return guard([&] {
    need_count(n, "n");
    need(wrench, "wrench");
    const graspd::Vec3 c = wrench_inputs(points, forces, n, center);
    graspd::wrench(points, forces, n, c, wrench);
  });
}

graspd_status graspd_wrench_adj(const double* points, const double* forces, int64_t n, const double* center,
                                double* adj_points, double* adj_forces, const double* adj_wrench) {
  return guard([&] {
    need_count(n, "n");
    need(adj_wrench, "adj_wrench");
    const graspd::Vec3 c = wrench_inputs(points, forces, n, center);
    graspd::adj_wrench(points, forces, n, c, adj_points, adj_forces, adj_wrench);
  });
}

graspd_status graspd_hand_contact(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_contact_params* params,
                                  int64_t B, const double* base, const double* q, const double* twist, double* forces,
                                  int64_t forces_capacity, double* wrench, double* phi, int64_t phi_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const graspd::SdfGrid& g = grid_of(sdf);
    const int64_t np = h.num_points();
    const HandBatch call = hand_batch(hand, B, base, q,
                                      {{forces, "forces", false, 3 * np, forces_capacity, "num_points x 3"},
                                       {phi, "phi", false, np, phi_capacity, "num_points"}});
    const graspd::ContactParams P = graspd::to_params(params);
    if (B == 0) return;
    if (twist) need_finite(twist, 6 * B, "twist");
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::hand_contact(h, g, P, call.base_of(b), call.q_of(b), twist ? twist + 6 * b : nullptr,
                           forces ? forces + 3 * np * b : nullptr, wrench ? wrench + 6 * b : nullptr,
                           phi ? phi + np * b : nullptr, w);
    });
  });
}

graspd_status graspd_hand_contact_adj(const graspd_hand* hand, const graspd_sdf* sdf,
                                      const graspd_contact_params* params, int64_t B, const double* base,
                                      const double* q, const double* twist, double* adj_base, double* adj_q,
                                      const double* adj_forces, const double* adj_wrench, double* forces_out,
                                      int64_t forces_out_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const graspd::SdfGrid& g = grid_of(sdf);
    const int64_t np = h.num_points(), nd = h.num_dofs();
    const HandBatch call =
        hand_batch(hand, B, base, q,
                   {{adj_base, "adj_base", true}, {adj_q, "adj_q", nd > 0},
                    {forces_out, "forces_out", false, 3 * np, forces_out_capacity, "num_points x 3"}});
    const graspd::ContactParams P = graspd::to_params(params);
    if (B == 0) return;
    if (twist) need_finite(twist, 6 * B, "twist");
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::adj_hand_contact(h, g, P, call.base_of(b), call.q_of(b), twist ? twist + 6 * b : nullptr,
                               adj_base + 7 * b, adj_q ? adj_q + nd * b : nullptr,
                               adj_forces ? adj_forces + 3 * np * b : nullptr, adj_wrench ? adj_wrench + 6 * b : nullptr,
                               forces_out ? forces_out + 3 * np * b : nullptr, w);
    });
  });
}

graspd_status graspd_hand_self_collision(const graspd_hand* hand, double k_n, int64_t B, const double* base,
                                         const double* q, double* energy) {
  return guard([&] {
    const HandBatch call = hand_batch(hand, B, base, q, {{energy, "energy", true}});
    need_finite(&k_n, 1, "k_n");
    if (B == 0) return;
    call.run([&](int64_t b, graspd::HandWork& w) {
      energy[b] = graspd::hand_self_collision(call.h, k_n, call.base_of(b), call.q_of(b), w);
    });
  });
}

graspd_status graspd_hand_self_collision_adj(const graspd_hand* hand, double k_n, int64_t B, const double* base,
                                             const double* q, double* adj_base, double* adj_q,
                                             const double* adj_energy) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const HandBatch call = hand_batch(hand, B, base, q,
                                      {{adj_base, "adj_base", true}, {adj_q, "adj_q", h.num_dofs() > 0},
                                       {adj_energy, "adj_energy", true}});
    need_finite(&k_n, 1, "k_n");
    if (B == 0) return;
    const int nd = h.num_dofs();
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::adj_hand_self_collision(h, k_n, call.base_of(b), call.q_of(b), adj_base + 7 * b,
                                      adj_q ? adj_q + nd * b : nullptr, adj_energy[b], w);
    });
  });
}

}  // extern "C"
