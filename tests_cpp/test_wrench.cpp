// contact/wrench: the net wrench against its definition, adj_wrench against central finite
// differences (random inputs, double precision), and += accumulation.
#include <cstdio>
#include <vector>

#include "check.hpp"
#include "common/rng.hpp"
#include "contact/wrench.hpp"

using namespace graspd;

static std::vector<double> random_values(Rng& rng, size_t n, double s) {
  std::vector<double> v(n);
  for (auto& x : v) x = (2 * rng.uniform() - 1) * s;
  return v;
}

TEST(wrench_matches_definition) {
  Rng rng(3);
  const int64_t n = 17;
  const std::vector<double> x = random_values(rng, 3 * n, 0.1), f = random_values(rng, 3 * n, 5.0);
  const Vec3 c(0.01, -0.02, 0.03);
  double w[6];
  wrench(x.data(), f.data(), n, c, w);
  Vec3 F = Vec3::Zero(), T = Vec3::Zero();
  for (int64_t i = 0; i < n; ++i) {
    const Vec3 xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]), fi(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    F += fi;
    T += (xi - c).cross(fi);
  }
  for (int k = 0; k < 3; ++k) {
    CHECK(w[k] == F[k]);
    CHECK(w[3 + k] == T[k]);
  }
  // No points: the zero wrench.
  double w0[6] = {1, 1, 1, 1, 1, 1};
  wrench(nullptr, nullptr, 0, c, w0);
  for (double v : w0) CHECK(v == 0);
}

TEST(adj_wrench) {
  Rng rng(11);
  const int64_t n = 9;
  double worst = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<double> x0 = random_values(rng, 3 * n, 0.1), f0 = random_values(rng, 3 * n, 5.0);
    const std::vector<double> a = random_values(rng, 6, 1.0);  // L = a . wrench
    const Vec3 c(rng.uniform() * 0.05, -rng.uniform() * 0.05, 0.02);
    // The adjoint accumulates: start from nonzero values and subtract them after.
    std::vector<double> ax(3 * n, 0.5), af(3 * n, -0.25);
    adj_wrench(x0.data(), f0.data(), n, c, ax.data(), af.data(), a.data());
    std::vector<double> an(6 * n);
    for (int64_t i = 0; i < 3 * n; ++i) {
      an[i] = ax[i] - 0.5;
      an[3 * n + i] = af[i] + 0.25;
    }
    std::vector<double> v0(x0);
    v0.insert(v0.end(), f0.begin(), f0.end());
    const auto L = [&](const std::vector<double>& v) {
      double w[6];
      wrench(v.data(), v.data() + 3 * n, n, c, w);
      double s = 0;
      for (int k = 0; k < 6; ++k) s += a[k] * w[k];
      return s;
    };
    const double err = check::fd_relative_error(L, v0, an, 1e-6);
    worst = std::max(worst, err);
    CHECK(err < 1e-8);
    // Either adjoint output may be NULL; the other gets the same values.
    std::vector<double> only_f(3 * n, 0.0);
    adj_wrench(x0.data(), f0.data(), n, c, nullptr, only_f.data(), a.data());
    for (int64_t i = 0; i < 3 * n; ++i) CHECK(only_f[i] == an[3 * n + i] || std::abs(only_f[i] - an[3 * n + i]) < 1e-15);
  }
  std::printf("    adj_wrench: max relative error %.3g\n", worst);
}

TEST_MAIN("wrench")
