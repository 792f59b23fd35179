// Exact mesh queries (MeshQuery): closest point against brute force, winding
// numbers and signs on closed, open and shifted meshes.
#include <cstdio>

#include "check.hpp"
#include "common/rng.hpp"
#include "mesh/mesh_query.hpp"
#include "mesh/triangle_distance.hpp"

using namespace graspd;

TEST(closest_matches_brute_force) {
  const TriMesh m = make_sphere(0.05, 3);
  const MeshQuery Q(m);
  Rng rng(1);
  double worst = 0;
  for (int t = 0; t < 500; ++t) {
    const Vec3 p((rng.uniform() - 0.5) * 0.3, (rng.uniform() - 0.5) * 0.3, (rng.uniform() - 0.5) * 0.3);
    double best = INFINITY;
    for (const auto& f : m.faces)
      best = std::min(best, closest_point_triangle(p, m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]));
    worst = std::max(worst, std::abs(Q.closest(p).dist - std::sqrt(best)));
  }
  CHECK(worst < 1e-15);
}

TEST(winding_number_and_sign) {
  TriMesh box = make_box(Vec3(0.1, 0.06, 0.04));
  box.transform(Pose{rpy_to_matrix(0.3, -0.2, 0.9), Vec3(1.0, -0.5, 0.2)});
  const MeshQuery Q(box);
  const Vec3 c(1.0, -0.5, 0.2);
  CHECK(std::abs(Q.winding_number(c) - 1.0) < 1e-9);
  CHECK(std::abs(Q.winding_number(c + Vec3(0.5, 0, 0))) < 1e-9);
  CHECK(Q.signed_distance(c) < -0.019 && Q.signed_distance(c) > -0.0201);
  // Far-field approximation on a finer mesh stays accurate.
  const MeshQuery S(make_sphere(0.05, 4));
  double worst = 0;
  Rng rng(2);
  for (int t = 0; t < 300; ++t) {
    const Vec3 p((rng.uniform() - 0.5) * 0.4, (rng.uniform() - 0.5) * 0.4, (rng.uniform() - 0.5) * 0.4);
    const double r = p.norm();
    if (std::abs(r - 0.05) < 0.005) continue;
    worst = std::max(worst, std::abs(S.winding_number(p) - (r < 0.05 ? 1.0 : 0.0)));
  }
  std::printf("    sphere winding number error %.2e\n", worst);
  CHECK(worst < 1e-2);
  // An open mesh (one face removed) still signs points far from the hole correctly.
  TriMesh open = make_sphere(0.05, 3);
  open.faces.pop_back();
  const MeshQuery O(open);
  CHECK(O.signed_distance(Vec3(0, 0, 0)) < 0);
  CHECK(O.signed_distance(Vec3(0.2, 0, 0)) > 0);
}

TEST_MAIN("mesh_query")
