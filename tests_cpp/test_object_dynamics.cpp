// mesh/mass_properties' object_dynamics (the object's simulation parameters): bit for bit the
// values the C ABI's graspd_sim_params_of_object computed before it moved out of capi (the
// formula is repeated here), the box fallback, and the ABI wrapper returning the same bits.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "check.hpp"
#include "common/error.hpp"
#include "graspd/graspd.h"
#include "mesh/mass_properties.hpp"

using namespace graspd;

// The computation graspd_sim_params_of_object held before (capi.cpp, 2026-12), verbatim.
static graspd_sim_params reference(const TriMesh& mesh, const Vec3& lo, const Vec3& hi, double mass, int* used_box) {
  bool box = mesh.faces.empty();
  MassProperties mp{};
  if (!box) {
    try {
      mp = mass_properties(mesh, 1000.0);
      box = !(mp.mass > 0);
    } catch (const Error& e) {
      box = true;
    }
  }
  graspd_sim_params r{};
  r.mass = mass;
  for (int k = 0; k < 9; ++k) r.inertia[k] = 0;
  if (!box) {
    for (int i = 0; i < 3; ++i) {
      r.com[i] = mp.com[i];
      for (int j = 0; j < 3; ++j) r.inertia[3 * i + j] = mp.inertia(i, j) * (mass / mp.mass);
    }
  } else {
    double e[3];
    for (int k = 0; k < 3; ++k) {
      r.com[k] = 0.5 * (lo[k] + hi[k]);
      e[k] = hi[k] - lo[k];
    }
    r.inertia[0] = mass / 12 * (e[1] * e[1] + e[2] * e[2]);
    r.inertia[4] = mass / 12 * (e[0] * e[0] + e[2] * e[2]);
    r.inertia[8] = mass / 12 * (e[0] * e[0] + e[1] * e[1]);
  }
  r.length = std::sqrt((r.inertia[0] + r.inertia[4] + r.inertia[8]) / (2 * mass));
  *used_box = box ? 1 : 0;
  return r;
}

static bool same_bits(const ObjectDynamics& d, const graspd_sim_params& r) {
  bool ok = d.mass == r.mass && d.length == r.length;
  for (int i = 0; i < 3; ++i) {
    ok = ok && d.com[i] == r.com[i];
    for (int j = 0; j < 3; ++j) ok = ok && d.inertia(i, j) == r.inertia[3 * i + j];
  }
  return ok;
}

TEST(object_dynamics_matches_the_former_abi_bit_for_bit) {
  TriMesh box = make_box(Vec3(0.06, 0.04, 0.02));
  box.transform(Pose{rpy_to_matrix(0.3, -0.5, 1.2), Vec3(0.1, -0.2, 0.05)});
  TriMesh inward = make_sphere(0.03, 2);
  for (auto& f : inward.faces) std::swap(f[1], f[2]);
  const TriMesh meshes[] = {box, make_sphere(0.04, 3), make_cylinder(0.02, 0.1), inward, TriMesh{}};
  const Vec3 lo(-0.05, -0.04, -0.03), hi(0.07, 0.02, 0.09);
  for (const TriMesh& m : meshes)
    for (double mass : {0.1, 2.0, 0.37}) {
      int box_ref = -1;
      const graspd_sim_params r = reference(m, lo, hi, mass, &box_ref);
      const ObjectDynamics d = object_dynamics(m, lo, hi, mass);
      CHECK(same_bits(d, r));
      CHECK(int(d.used_box) == box_ref);
    }
  CHECK(!object_dynamics(box, lo, hi, 1.0).used_box);
  CHECK(object_dynamics(inward, lo, hi, 1.0).used_box);  // refused mesh: the box stands in
  CHECK(object_dynamics(TriMesh{}, lo, hi, 1.0).used_box);
  bool threw = false;
  try {
    object_dynamics(box, lo, hi, 0.0);
  } catch (const Error& e) {
    threw = e.status() == GRASPD_ERR_INVALID_ARGUMENT && std::string(e.what()).find("mass must be > 0") == 0;
  }
  CHECK(threw);
}

TEST(sim_params_of_object_is_the_wrapper) {
  TriMesh m = make_sphere(0.04, 3);
  std::vector<double> v;
  std::vector<int32_t> f;
  for (const Vec3& p : m.vertices) v.insert(v.end(), {p[0], p[1], p[2]});
  for (const auto& t : m.faces) f.insert(f.end(), {t[0], t[1], t[2]});
  graspd_sdf* s = nullptr;
  CHECK(graspd_sdf_create_from_arrays(v.data(), int64_t(m.vertices.size()), f.data(), int64_t(m.faces.size()), 24,
                                      0.01, &s) == GRASPD_OK);
  graspd_sim_params p;
  graspd_sim_params_default(&p);
  p.dt = 3e-5;
  p.gravity[2] = -9.8;
  int used_box = -1;
  CHECK(graspd_sim_params_of_object(s, 0.25, &p, &used_box) == GRASPD_OK);
  graspd_sdf_info info;
  CHECK(graspd_sdf_get_info(s, &info) == GRASPD_OK);
  const ObjectDynamics d = object_dynamics(m, load3(info.bbox_min), load3(info.bbox_max), 0.25);
  CHECK(same_bits(d, p) && used_box == 0);
  CHECK(p.dt == 3e-5 && p.gravity[2] == -9.8 && p.gravity[0] == 0);  // left as they were
  CHECK(graspd_sim_params_of_object(s, -1.0, &p, nullptr) == GRASPD_ERR_INVALID_ARGUMENT);
  CHECK(std::string(graspd_last_error()).find("mass must be > 0") != std::string::npos);
  graspd_sdf_destroy(s);
}

TEST_MAIN("object_dynamics")
