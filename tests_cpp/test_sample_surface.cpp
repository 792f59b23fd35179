// mesh/sample_surface: the area table picks triangles in proportion to their area (exactly
// for stratified fractions, statistically for random ones), points are uniform on their
// triangle, and farthest-point selection spreads its picks.
#include <algorithm>
#include <cstdio>

#include "check.hpp"
#include "common/rng.hpp"
#include "mesh/sample_surface.hpp"

using namespace graspd;

// Three triangles of areas 1, 0 (degenerate: dropped) and 3, tagged 10, 11, 12.
static SurfaceSampler three_triangles() {
  return SurfaceSampler({{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0), 10},
                         {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(2, 0, 1), 11},
                         {Vec3(0, 0, 2), Vec3(3, 0, 2), Vec3(0, 0, 4), 12}});
}

TEST(area_table) {
  const SurfaceSampler s = three_triangles();
  CHECK(s.triangles().size() == 2);  // the degenerate one is dropped
  CHECK(s.triangles()[0].source == 10 && s.triangles()[1].source == 12);
  CHECK_NEAR(s.total_area(), 4.0, 1e-15);
  CHECK(s.triangle_at(0.0) == 0);
  CHECK(s.triangle_at(0.25) == 0);        // cdf[0] = 0.25: u <= cdf[t] picks t
  CHECK(s.triangle_at(0.2500001) == 1);
  CHECK(s.triangle_at(0.9999999999) == 1);
  CHECK(s.triangle_at(2.0) == 1);         // past the end: the last triangle
  CHECK(SurfaceSampler().empty());
  CHECK(SurfaceSampler({{Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2), 0}}).empty());
  CHECK(SurfaceSampler({{Vec3(0, 0, 0), Vec3(NAN, 0, 0), Vec3(0, 1, 0), 0}}).empty());
}

TEST(area_weighting_is_statistically_right) {
  const SurfaceSampler s = three_triangles();
  Rng rng(1);
  const int n = 200000;
  int big = 0;
  Vec3 mean_small = Vec3::Zero();
  int n_small = 0;
  for (int i = 0; i < n; ++i) {
    const SurfacePoint p = s.sample(rng.uniform(), rng);
    if (p.source == 12) {
      ++big;
      CHECK(std::abs(p.position.z() - 2) <= 2 + 1e-12 && std::abs(p.position.y()) == 0);
      CHECK((p.normal - Vec3(0, -1, 0)).norm() < 1e-15);  // (b - a) x (c - a) = (3,0,0) x (0,0,2)
    } else {
      CHECK(p.source == 10);
      // Inside triangle (0,0,0), (2,0,0), (0,1,0): x >= 0, y >= 0, x / 2 + y <= 1.
      CHECK(p.position.x() >= 0 && p.position.y() >= 0 && p.position.x() / 2 + p.position.y() <= 1 + 1e-12);
      mean_small += p.position;
      ++n_small;
    }
  }
  // Area 3 of 4: the fraction is 0.75 within 5 standard deviations (sqrt(p (1 - p) / n)).
  const double frac = double(big) / n, sigma = std::sqrt(0.75 * 0.25 / n);
  std::printf("    fraction on the area-3 triangle: %.5f (expected 0.75 +- %.5f)\n", frac, sigma);
  CHECK(std::abs(frac - 0.75) < 5 * sigma);
  // Uniform on the triangle: the mean is its centroid (2/3, 1/3, 0); each coordinate's
  // standard deviation is below 0.5, so 5 sigma of the mean is < 2.5 / sqrt(n_small).
  mean_small /= n_small;
  CHECK((mean_small - Vec3(2.0 / 3, 1.0 / 3, 0)).norm() < 2.5 / std::sqrt(double(n_small)));
}

// Stratified fractions (i + r) / m: every triangle gets its share of the m samples to
// within one, for any seed.
TEST(stratified_counts_follow_area) {
  TriMesh box = make_box(Vec3(0.01, 0.03, 0.07));
  const SurfaceSampler s = SurfaceSampler::of_mesh(box);
  CHECK(s.triangles().size() == box.faces.size());
  CHECK_NEAR(s.total_area(), box.area(), 1e-15);
  const int m = 10000;
  Rng rng(4);
  std::vector<int> count(box.faces.size(), 0);
  for (int i = 0; i < m; ++i) ++count[size_t(s.sample((i + rng.uniform()) / m, rng).source)];
  double worst = 0;
  for (size_t f = 0; f < box.faces.size(); ++f) {
    const auto& t = box.faces[f];
    const double a = 0.5 * (box.vertices[t[1]] - box.vertices[t[0]]).cross(box.vertices[t[2]] - box.vertices[t[0]]).norm();
    worst = std::max(worst, std::abs(count[f] - m * a / s.total_area()));
  }
  std::printf("    largest |count - m area / total| over the box's faces: %.3f\n", worst);
  CHECK(worst <= 1.0 + 1e-9);
}

TEST(same_draws_same_points) {
  const SurfaceSampler s = SurfaceSampler::of_mesh(make_sphere(0.02));
  Rng a(9), b(9);
  for (int i = 0; i < 100; ++i) {
    const SurfacePoint p = s.sample(a.uniform(), a), q = s.sample(b.uniform(), b);
    CHECK(p.position == q.position && p.normal == q.normal && p.source == q.source);
    CHECK(std::abs(p.normal.norm() - 1) < 1e-15);
    CHECK(p.normal.dot(p.position) > 0);  // outward on a sphere about the origin
  }
}

TEST(farthest_point_selection_spreads) {
  // On a line 0, 1, ..., 100: 0 first, then the far end, then the middle.
  std::vector<Vec3> line;
  for (int i = 0; i <= 100; ++i) line.push_back(Vec3(i, 0, 0));
  const std::vector<int64_t> c = farthest_point_selection(line, 3);
  CHECK(c.size() == 3 && c[0] == 0 && c[1] == 100 && c[2] == 50);
  // Ties go to the lowest index: four corners of a square, from corner 0.
  const std::vector<Vec3> sq = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)};
  const std::vector<int64_t> c2 = farthest_point_selection(sq, 3);
  CHECK(c2.size() == 3 && c2[0] == 0 && c2[1] == 3 && c2[2] == 1);
  // k >= n: all points in order; k = 0: none.
  CHECK(farthest_point_selection(sq, 4) == std::vector<int64_t>({0, 1, 2, 3}));
  CHECK(farthest_point_selection(sq, 9) == std::vector<int64_t>({0, 1, 2, 3}));
  CHECK(farthest_point_selection(sq, 0).empty());
  CHECK(farthest_point_selection({}, 3).empty());
  // Random points: the picks are at least the covering radius apart (the greedy
  // 2-approximation's invariant), and further apart than the first k points are.
  Rng rng(3);
  std::vector<Vec3> pts(2000);
  for (auto& p : pts) p = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
  const int k = 40;
  const std::vector<int64_t> sel = farthest_point_selection(pts, k);
  CHECK(int(sel.size()) == k);
  auto min_separation = [&](const std::vector<int64_t>& idx) {
    double d = INFINITY;
    for (size_t i = 0; i < idx.size(); ++i)
      for (size_t j = i + 1; j < idx.size(); ++j) d = std::min(d, (pts[size_t(idx[i])] - pts[size_t(idx[j])]).norm());
    return d;
  };
  double cover = 0;
  for (const Vec3& p : pts) {
    double d = INFINITY;
    for (int64_t i : sel) d = std::min(d, (p - pts[size_t(i)]).norm());
    cover = std::max(cover, d);
  }
  std::vector<int64_t> first(k);
  for (int i = 0; i < k; ++i) first[size_t(i)] = i;
  const double sep = min_separation(sel), sep_first = min_separation(first);
  std::printf("    %d of %zu points: separation %.4f, covering radius %.4f (first %d: separation %.4f)\n", k,
              pts.size(), sep, cover, k, sep_first);
  CHECK(sep >= cover);
  CHECK(sep > 2 * sep_first);
  std::vector<int64_t> sorted = sel;
  std::sort(sorted.begin(), sorted.end());
  CHECK(std::unique(sorted.begin(), sorted.end()) == sorted.end());  // no point twice
}

TEST_MAIN("sample_surface")
