// C ABI of object dynamics and the simulation metric: mass properties, the simulation
// parameters of an object (mesh/mass_properties computes them), L_grasp and its adjoint.
#include <cmath>

#include "capi/capi_internal.hpp"
#include "contact/grasp_metric.hpp"
#include "mesh/mass_properties.hpp"

using namespace graspd::capi;
using graspd::fail;

extern "C" {

graspd_status graspd_sdf_mass_properties(const graspd_sdf* sdf, double density, graspd_mass_properties* out) {
  return guard([&] {
    need(sdf, "sdf");
    need(out, "out");
    if (sdf->mesh.faces.empty())
      fail(GRASPD_ERR_INVALID_ARGUMENT, "this grid has no mesh for mass properties (its file was saved without one)");
    const graspd::MassProperties mp = graspd::mass_properties(sdf->mesh, density);
    graspd_mass_properties r{};
    r.volume = mp.volume;
    r.mass = mp.mass;
    for (int i = 0; i < 3; ++i) {
      r.com[i] = mp.com[i];
      for (int j = 0; j < 3; ++j) r.inertia[3 * i + j] = mp.inertia(i, j);
    }
    *out = r;
  });
}

void graspd_sim_params_default(graspd_sim_params* p) {
  if (!p) return;
  *p = graspd_sim_params{};
  p->dt = 1e-5;
  p->mass = 0.1;
  for (int i = 0; i < 3; ++i) p->inertia[4 * i] = 1e-4;
  p->length = 0.05;
}

graspd_status graspd_sim_params_of_object(const graspd_sdf* sdf, double mass, graspd_sim_params* p, int* used_box) {
  return guard([&] {
    need(sdf, "sdf");
    need(p, "p");
    const graspd::ObjectDynamics d = graspd::object_dynamics(sdf->mesh, sdf->grid.bbox_min, sdf->grid.bbox_max, mass);
    graspd_sim_params r = *p;
    r.mass = d.mass;
    for (int i = 0; i < 3; ++i) {
      r.com[i] = d.com[i];
      for (int j = 0; j < 3; ++j) r.inertia[3 * i + j] = d.inertia(i, j);
    }
    r.length = d.length;
    *p = r;
    if (used_box) *used_box = d.used_box ? 1 : 0;
  });
}

graspd_status graspd_grasp_metric(const graspd_hand* hand, const graspd_sdf* sdf, const graspd_contact_params* contact,
                                  const graspd_sim_params* sim, int64_t M, const double* initial, int64_t B,
                                  const double* base, const double* q, double* L, double* per_sim) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const graspd::SdfGrid& g = grid_of(sdf);
    const HandBatch call = hand_batch(hand, B, base, q);
    const graspd::ContactParams P = graspd::to_params(contact);
    const graspd::SimParams S = to_sim(sim, M, initial);
    if (B == 0) return;
    need(L, "L");
    call.run([&](int64_t b, graspd::HandWork& w) {
      L[b] = graspd::grasp_metric(h, g, P, S, call.base_of(b), call.q_of(b), per_sim ? per_sim + M * b : nullptr, w);
    });
  });
}

graspd_status graspd_grasp_metric_adj(const graspd_hand* hand, const graspd_sdf* sdf,
                                      const graspd_contact_params* contact, const graspd_sim_params* sim, int64_t M,
                                      const double* initial, int64_t B, const double* base, const double* q,
                                      double* adj_base, double* adj_q, const double* adj_L) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const graspd::SdfGrid& g = grid_of(sdf);
    const HandBatch call =
        hand_batch(hand, B, base, q, {{adj_base, "adj_base", true}, {adj_q, "adj_q", h.num_dofs() > 0}});
    const graspd::ContactParams P = graspd::to_params(contact);
    const graspd::SimParams S = to_sim(sim, M, initial);
    if (B == 0) return;
    need(adj_L, "adj_L");
    need_finite(adj_L, B, "adj_L");
    const int nd = h.num_dofs();
    call.run([&](int64_t b, graspd::HandWork& w) {
      graspd::adj_grasp_metric(h, g, P, S, call.base_of(b), call.q_of(b), adj_base + 7 * b,
                               adj_q ? adj_q + nd * b : nullptr, adj_L[b], w);
    });
  });
}

}  // extern "C"
