// Exact mesh queries (MeshQuery): closest point and ray casts against brute force,
// winding numbers and signs on closed, open and shifted meshes.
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

// Brute force, by another formula than MeshQuery::ray's: the ray meets the triangle's plane,
// and the point's barycentric coordinates are all >= 0.
static double brute_ray(const TriMesh& m, const Vec3& o, const Vec3& d, int* face, double t_min = 0) {
  double best = INFINITY;
  *face = -1;
  for (size_t i = 0; i < m.faces.size(); ++i) {
    const Vec3 &a = m.vertices[m.faces[i][0]], &b = m.vertices[m.faces[i][1]], &c = m.vertices[m.faces[i][2]];
    const Vec3 n = (b - a).cross(c - a);
    const double den = n.dot(d);
    if (den == 0) continue;
    const double t = n.dot(a - o) / den;
    if (!(t > t_min) || t >= best) continue;
    const Vec3 x = o + t * d;
    const double nn = n.squaredNorm();
    const double u = (c - b).cross(x - b).dot(n) / nn, v = (a - c).cross(x - c).dot(n) / nn, w = 1 - u - v;
    if (u >= -1e-12 && v >= -1e-12 && w >= -1e-12) best = t, *face = int(i);
  }
  return best;
}

TEST(ray_matches_brute_force) {
  TriMesh m = make_sphere(0.05, 3);
  TriMesh box = make_box(Vec3(0.1, 0.06, 0.04));
  box.transform(Pose{rpy_to_matrix(0.3, -0.2, 0.9), Vec3(0.06, -0.02, 0.01)});
  const int nv = int(m.vertices.size());
  for (const Vec3& v : box.vertices) m.vertices.push_back(v);
  for (const auto& f : box.faces) m.faces.push_back({f[0] + nv, f[1] + nv, f[2] + nv});  // two overlapping shells
  const MeshQuery Q(m);
  Rng rng(3);
  int hits = 0, misses = 0, inside = 0;
  double worst = 0;
  for (int t = 0; t < 2000; ++t) {
    // From outside toward the meshes (a few aimed to miss), and from inside the sphere.
    const bool from_inside = t % 5 == 0;
    const Vec3 o = from_inside ? Vec3(0.02 * (rng.uniform() - 0.5), 0.02 * (rng.uniform() - 0.5), 0.0)
                               : Vec3(0.3 * (rng.uniform() - 0.5), 0.3 * (rng.uniform() - 0.5), 0.2);
    const Vec3 aim(0.2 * (rng.uniform() - 0.5), 0.2 * (rng.uniform() - 0.5), 0.2 * (rng.uniform() - 0.5));
    const Vec3 d = (aim - o) * (0.5 + rng.uniform());  // any length: t scales with it
    int face;
    const double want = brute_ray(m, o, d, &face);
    const MeshQuery::Hit h = Q.ray(o, d, 0.0, INFINITY);
    if (want == INFINITY) {
      if (h.face >= 0) std::printf("    brute miss, ray t %.17g face %d\n", h.t, h.face);
      CHECK(h.face < 0 && h.t == INFINITY);
      ++misses;
      continue;
    }
    CHECK(h.face >= 0);
    if (h.face < 0) continue;
    worst = std::max(worst, std::abs(h.t - want) * d.norm());
    ++hits, inside += from_inside;
    // A window that ends before the first hit sees nothing; one that starts after it, the next.
    CHECK(Q.ray(o, d, 0.0, 0.999 * want).face < 0);
    int next_face;
    const double want_next = brute_ray(m, o, d, &next_face, 1.0001 * want);
    const MeshQuery::Hit next = Q.ray(o, d, 1.0001 * want, INFINITY);
    CHECK(want_next == INFINITY ? next.face < 0 : std::abs(next.t - want_next) * d.norm() < 1e-14);
  }
  std::printf("    %d hits (%d from inside), %d misses, worst distance error %.2e m\n", hits, inside, misses, worst);
  CHECK(hits > 900 && misses > 100 && inside > 300);
  CHECK(worst < 1e-14);
  // Axis-aligned rays (zero components: the slab test's infinities) along a box face.
  const MeshQuery B(make_box(Vec3(0.1, 0.1, 0.1)));
  const MeshQuery::Hit x = B.ray(Vec3(-1, 0.01, 0.02), Vec3(1, 0, 0), 0.0, INFINITY);
  CHECK(x.face >= 0 && std::abs(x.t - 0.95) < 1e-15);
  CHECK(B.ray(Vec3(-1, 0.2, 0.0), Vec3(1, 0, 0), 0.0, INFINITY).face < 0);
  // Origins on the planes of the box's faces (0 * inf in the slab test), and rays through its
  // edges and corners (shared by two or more triangles): hit, at the exact distance.
  for (const Vec3& o : {Vec3(0, 0.05, 1), Vec3(0.05, 0.05, 1), Vec3(0.05, 0.0, 1), Vec3(0.05, -0.05, 1), Vec3(0, 0, 1),
                        Vec3(0.02, 0.03, 1)}) {
    const MeshQuery::Hit h = B.ray(o, Vec3(0, 0, -1), 0.0, INFINITY);
    CHECK(h.face >= 0 && std::abs(h.t - 0.95) < 1e-15);
  }
  CHECK(B.ray(Vec3(0, 0.0500001, 1), Vec3(0, 0, -1), 0.0, INFINITY).face < 0);
  // A zero-area triangle (exactly collinear, and collinear but for 1e-16 m, where det is
  // rounding) is never hit, not even by a ray crossing its line; the mesh's other triangle is.
  TriMesh sliver;
  sliver.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0),     Vec3(0, 0, 5),
                     Vec3(1, 0, 5), Vec3(0, 1, 5), Vec3(2, 0, 1e-16)};
  sliver.faces = {{0, 1, 2}, {3, 4, 5}, {0, 1, 6}};
  const MeshQuery S(sliver);
  CHECK(S.ray(Vec3(0.5, -1, 0), Vec3(0, 1, 0), 0.0, INFINITY).face < 0);
  CHECK(S.ray(Vec3(1.5, -1, 0), Vec3(0, 1, 0), 0.0, INFINITY).face < 0);
  const MeshQuery::Hit up = S.ray(Vec3(0.2, 0.2, 0), Vec3(0, 0, 1), 0.0, INFINITY);
  CHECK(up.face == 1 && std::abs(up.t - 5) < 1e-15);
}

TEST_MAIN("mesh_query")
