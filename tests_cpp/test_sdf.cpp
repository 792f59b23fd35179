// Object SDF grids: accuracy against analytic SDFs, sign robustness, query and
// its adjoint (adj_sdf_query, via sdf_eval's Hessian) against finite differences.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "check.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "mesh/triangle_distance.hpp"
#include "sdf/grid.hpp"
#include "sdf/grid_sample_block.hpp"

using namespace graspd;

static double box_sdf(const Vec3& p, const Vec3& half) {
  const Vec3 q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

static double sdf_at(const SdfGrid& g, const Vec3& x) {
  Vec3 gr;
  return sdf_eval(g, x, gr, nullptr);
}

TEST(box_matches_analytic) {
  const Vec3 size(0.08, 0.05, 0.03);
  const SdfGrid g = build_sdf(make_box(size), 64, 0.01);
  double band_err = 0, far_err = 0, far_max = 0;
  int wrong_sign = 0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double exact = box_sdf(g.node(i, j, k), 0.5 * size);
        const double v = g.values[g.index(i, j, k)];
        const double err = std::abs(v - exact);
        if (std::abs(exact) <= 2 * g.h) band_err = std::max(band_err, err);
        else {
          far_err = std::max(far_err, err);
          far_max = std::max(far_max, std::abs(v) - std::abs(exact));
        }
        if (std::abs(exact) > 1e-9 && (v < 0) != (exact < 0)) ++wrong_sign;
      }
  std::printf("    box: band error %.3g m, far error %.3g m (h = %.3g m)\n", band_err, far_err, g.h);
  CHECK(band_err < 1e-7);
  CHECK(far_err <= std::sqrt(3.0) * g.h);
  CHECK(far_max >= -1e-7);  // far field never below the true distance
  CHECK(wrong_sign == 0);
  CHECK(g.unreliable_line_fraction == 0);
}

TEST(sphere_matches_analytic) {
  const double R = 0.05;
  const TriMesh m = make_sphere(R, 4);
  const SdfGrid g = build_sdf(m, 48, 0.02);
  // The icosphere lies inside the sphere by at most its sagitta.
  double sag = 0;
  for (const auto& f : m.faces) sag = std::max(sag, R - ((m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3).norm());
  double err = 0;
  int wrong = 0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double exact = g.node(i, j, k).norm() - R;
        const double v = g.values[g.index(i, j, k)];
        if (std::abs(exact) <= 2 * g.h - sag) err = std::max(err, std::abs(v - exact));  // band of the mesh
        if (std::abs(exact) > sag + 1e-9 && (v < 0) != (exact < 0)) ++wrong;
      }
  std::printf("    sphere: band error %.3g m, sagitta %.3g m\n", err, sag);
  CHECK(err <= sag + 1e-6);
  CHECK(wrong == 0);
}

TEST(sign_ignores_winding) {
  TriMesh m = make_sphere(0.04, 3);
  const SdfGrid ref = build_sdf(m, 40, 0.01);
  for (size_t i = 0; i < m.faces.size(); i += 2) std::swap(m.faces[i][1], m.faces[i][2]);
  const SdfGrid g = build_sdf(m, 40, 0.01);
  double diff = 0;
  for (size_t i = 0; i < g.values.size(); ++i) diff = std::max(diff, double(std::abs(g.values[i] - ref.values[i])));
  CHECK(diff == 0);
}

TEST(sign_survives_small_holes) {
  TriMesh m = make_sphere(0.05, 4);
  // Remove a few faces spread over the sphere.
  std::vector<Eigen::Vector3i> kept;
  for (size_t i = 0; i < m.faces.size(); ++i)
    if (i % 600 != 7) kept.push_back(m.faces[i]);
  const size_t removed = m.faces.size() - kept.size();
  m.faces = kept;
  const SdfGrid g = build_sdf(m, 48, 0.01);
  int64_t total = 0, agree = 0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double exact = g.node(i, j, k).norm() - 0.05;
        if (std::abs(exact) <= 2 * g.h) continue;
        ++total;
        agree += ((g.values[g.index(i, j, k)] < 0) == (exact < 0));
      }
  std::printf("    %zu holes: %.4f%% of far nodes with the right sign, %.3f%% rays open\n", removed,
              100.0 * agree / total, 100 * g.unreliable_line_fraction);
  CHECK(g.unreliable_line_fraction > 0);
  CHECK(double(agree) / total >= 0.999);
}

TEST(query_interpolates_and_extends) {
  const Vec3 size(0.06, 0.04, 0.05);
  const SdfGrid g = build_sdf(make_box(size), 32, 0.01);
  // At nodes the query returns the node value.
  const int64_t i = 5, j = 7, k = 9;
  CHECK_NEAR(sdf_at(g, g.node(i, j, k)), g.values[g.index(i, j, k)], 1e-12);
  // Outside the grid: value at the clamped point plus the distance to it.
  const Vec3 far(0.3, 0.01, -0.002);
  Vec3 clamped = far;
  clamped.x() = g.origin.x() + g.h * (g.dims[0] - 1);
  CHECK_NEAR(sdf_at(g, far), sdf_at(g, clamped) + (far - clamped).norm(), 1e-12);
  CHECK_NEAR(sdf_at(g, far), box_sdf(far, 0.5 * size), 2 * g.h);
}

// Adjoint of the query: L = a * phi(x) + w . grad(x); dL/dx = a grad + H w.
TEST(adj_sdf_query) {
  const SdfGrid g = build_sdf(make_sphere(0.05, 3), 32, 0.01);
  Rng rng(3);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Points inside the grid, and outside along one, two or three axes.
    const double span = trial < 100 ? 0.06 : 0.15;
    const Vec3 x((2 * rng.uniform() - 1) * span, (2 * rng.uniform() - 1) * span, (2 * rng.uniform() - 1) * span);
    const double a = 2 * rng.uniform() - 1;
    const Vec3 w(2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1);
    Vec3 gr;
    Mat3 H;
    sdf_eval(g, x, gr, &H);
    const Vec3 an = a * gr + H * w;
    auto L = [&](const std::vector<double>& p) {
      Vec3 gg;
      const double phi = sdf_eval(g, Vec3(p[0], p[1], p[2]), gg, nullptr);
      return a * phi + w.dot(gg);
    };
    const double err = check::fd_relative_error(L, {x[0], x[1], x[2]}, {an[0], an[1], an[2]}, 1e-7);
    worst = std::max(worst, err);
  }
  std::printf("    adj_sdf_query: max relative error %.3g over 200 points\n", worst);
  CHECK(worst < 1e-6);
}

// The blocked (AVX2 where available) sampler gives bitwise the scalar results.
TEST(sample_block_matches_scalar) {
  const SdfGrid g = build_sdf(make_sphere(0.05, 3), 40, 0.01);
  Rng rng(17);
  const int n = 1003;
  std::vector<double> x(n), y(n), z(n), phi(n), gx(n), gy(n), gz(n);
  for (int i = 0; i < n; ++i) {
    const double s = i % 3 == 0 ? 0.3 : 0.07;  // inside the grid, and outside along some axes
    x[i] = (2 * rng.uniform() - 1) * s;
    y[i] = (2 * rng.uniform() - 1) * s;
    z[i] = (2 * rng.uniform() - 1) * s;
  }
  // Edge coordinates on one axis of every seventh point: nodes, the grid's bounds and one ulp
  // either side of them, zeros of both signs, and non-finite values.
  std::vector<double> edges[3];
  for (int k = 0; k < 3; ++k) {
    const double lo = g.origin[k], hi = g.origin[k] + double(g.dims[k] - 1) * g.h;
    for (double v : {lo, hi, g.origin[k] + 7 * g.h})
      for (double w : {v, std::nextafter(v, -1.0), std::nextafter(v, 1.0)}) edges[k].push_back(w);
    for (double w : {0.0, -0.0, double(NAN), double(INFINITY), -double(INFINITY)}) edges[k].push_back(w);
  }
  for (int i = 0, e = 0; i < n; i += 7, ++e) {
    const int k = e % 3;
    (k == 0 ? x : k == 1 ? y : z)[i] = edges[k][size_t(e / 3) % edges[k].size()];
  }
  std::vector<double> txy(n), txz(n), tyz(n), ex(n), ey(n), ez(n), dist(n);
  std::vector<unsigned char> in(n);
  SdfBlockHessian H;
  H.txy = txy.data(), H.txz = txz.data(), H.tyz = tyz.data(), H.ex = ex.data(), H.ey = ey.data(), H.ez = ez.data();
  H.dist = dist.data(), H.in = in.data();
  // Without a corner cache, then with one three times: all cells new, the same points
  // again (every corner from the cache), then a third of them moved by up to a cell.
  std::vector<int32_t> cell(n, -1);
  std::vector<float> corners(8 * size_t(n));
  SdfCornerCache cache{cell.data(), corners.data()};
  int mismatches = 0;
  for (int pass = 0; pass < 4; ++pass) {
  if (pass == 3)
    for (int i = 0; i < n; i += 3) x[i] += (2 * rng.uniform() - 1) * g.h, z[i] -= rng.uniform() * g.h;
  sdf_sample_block(g, n, x.data(), y.data(), z.data(), phi.data(), gx.data(), gy.data(), gz.data(), &H,
                   pass ? &cache : nullptr);
  // Bitwise (signs of zero included), a NaN matching any NaN.
  auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0; };
  for (int i = 0; i < n; ++i) {
    const SdfSample s = sdf_sample<true>(g, Vec3(x[i], y[i], z[i]));
    const SdfSample b = H.sample(i, phi[i], Vec3(gx[i], gy[i], gz[i]));
    bool ok = same(s.phi, phi[i]) && same(s.txy, b.txy) && same(s.txz, b.txz) && same(s.tyz, b.tyz) &&
              same(s.dist, b.dist);
    for (int k = 0; k < 3; ++k) ok = ok && same(s.grad[k], b.grad[k]) && same(s.e[k], b.e[k]) && s.in[k] == b.in[k];
    const Mat3 Hs = sdf_hessian(s), Hb = sdf_hessian(b);
    for (int k = 0; k < 9; ++k) ok = ok && same(Hs.data()[k], Hb.data()[k]);
    mismatches += !ok;
  }
  }
  std::printf("    sample block (%s, with and without corner cache): %d of %d differ from scalar\n",
              sdf_sample_block_uses_avx2() ? "AVX2" : "scalar", mismatches, 4 * n);
  CHECK(mismatches == 0);
}

TEST(save_load_roundtrip) {
  const SdfGrid g = build_sdf(make_box(Vec3(0.03, 0.03, 0.03)), 16, 0.005);
  const std::string path = (std::filesystem::temp_directory_path() / "graspd_test_grid.sdf").string();
  save_sdf(g, make_box(Vec3(0.03, 0.03, 0.03)), path);
  const SdfGrid h = load_sdf(path);
  CHECK(h.dims[0] == g.dims[0] && h.dims[1] == g.dims[1] && h.dims[2] == g.dims[2]);
  CHECK(h.values == g.values);
  CHECK(h.h == g.h && h.origin == g.origin);
  // A truncated file is refused with a message.
  std::filesystem::resize_file(path, 100);
  bool threw = false;
  try {
    load_sdf(path);
  } catch (const Error& e) {
    threw = e.status() == GRASPD_ERR_PARSE && std::string(e.what()).find("truncated") != std::string::npos;
  }
  CHECK(threw);
  std::filesystem::remove(path);
}

static std::string build_error(const TriMesh& m, graspd_status* st) {
  try {
    build_sdf(m, 16, 0.01);
  } catch (const Error& e) {
    *st = e.status();
    return e.what();
  }
  *st = GRASPD_OK;
  return "";
}

TEST(bad_meshes_are_refused) {
  graspd_status st;
  TriMesh empty;
  CHECK(build_error(empty, &st).find("empty") != std::string::npos && st == GRASPD_ERR_INVALID_MESH);
  TriMesh line;
  line.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  line.faces = {Eigen::Vector3i(0, 1, 2)};
  CHECK(build_error(line, &st).find("degenerate") != std::string::npos && st == GRASPD_ERR_INVALID_MESH);
  TriMesh nan = make_box(Vec3(1, 1, 1));
  nan.vertices[3].x() = NAN;
  CHECK(build_error(nan, &st).find("not finite") != std::string::npos && st == GRASPD_ERR_NON_FINITE);
  TriMesh open;  // a single square: encloses nothing
  open.vertices = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.1, 0.1, 0), Vec3(0, 0.1, 0)};
  open.faces = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  const std::string msg = build_error(open, &st);
  CHECK_MSG(st == GRASPD_ERR_INVALID_MESH, msg);
}

TEST_MAIN("sdf")
