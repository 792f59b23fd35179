// Contact forces (contact.hpp): the normal-force and friction laws, and adj_contact_force
// (exact and leaky) against central finite differences.
#include <algorithm>
#include <cstdio>

#include "check.hpp"
#include "common/rng.hpp"
#include "contact/contact.hpp"
#include "contact_fixtures.hpp"

using namespace graspd;

TEST(normal_force_and_friction_laws) {
  const SdfGrid& g = object_grid();
  ContactParams P;
  const Vec3 x(0, 0, 0.039);  // 1 mm inside the top of the sphere
  double d;
  const Vec3 f0 = contact_force(g, P, x, Vec3::Zero(), &d);
  CHECK(d < 0);
  CHECK_NEAR(f0.norm(), -P.k_n * d, 1e-9 * P.k_n);
  CHECK(f0.z() < 0);  // pushes the object away from the hand point (down, into the object)
  // Slow sliding: viscous regime f_t = -k_f v_t.
  const Vec3 slow(1e-8, 0, 0);
  const Vec3 ft_slow = contact_force(g, P, x, slow, nullptr) - f0;
  Vec3 gr;
  sdf_eval(g, x, gr, nullptr);
  const Vec3 n = gr.normalized();
  CHECK(((ft_slow + P.k_f * (slow - slow.dot(n) * n)).norm()) < 1e-9);
  // Fast sliding: Coulomb cap mu |f_n|.
  const Vec3 fast(0.5, 0, 0);
  const Vec3 ft_fast = contact_force(g, P, x, fast, nullptr) - f0;
  CHECK_NEAR(ft_fast.norm(), P.mu * f0.norm(), 1e-6 * f0.norm());
  CHECK(ft_fast.x() < 0);
  // Outside: no force at all.
  CHECK(contact_force(g, P, Vec3(0, 0, 0.06), fast, &d).norm() == 0 && d > 0);
  // The level-set offset r moves the surface outward.
  P.r = 0.03;
  CHECK(contact_force(g, P, Vec3(0, 0, 0.06), Vec3::Zero(), &d).norm() > 0 && d < 0);
}

// Exact gradient (alpha = 0) against finite differences, both friction regimes.
TEST(adj_contact_force) {
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0;
  P.r = 0.002;
  Rng rng(21);
  double worst = 0;
  int tested = 0;
  for (int trial = 0; trial < 400 && tested < 200; ++trial) {
    const Vec3 x = Vec3(rand_vec(rng, 1.0)).normalized() * (0.04 + 0.004 * (rng.uniform() - 0.7));
    const Vec3 v = rand_vec(rng, trial % 2 ? 1e-6 : 0.3);  // viscous or Coulomb regime
    double d;
    contact_force(g, P, x, v, &d);
    if (d > -1e-5) continue;  // the kink of min(d, 0) is not smooth
    ++tested;
    const Vec3 w = rand_vec(rng, 1.0);
    Vec3 adj_x = Vec3::Zero(), adj_v = Vec3::Zero();
    adj_contact_force(g, P, x, v, adj_x, &adj_v, w);
    auto L = [&](const std::vector<double>& p) {
      return w.dot(contact_force(g, P, Vec3(p[0], p[1], p[2]), Vec3(p[3], p[4], p[5]), nullptr));
    };
    const double err = check::fd_relative_error(L, {x[0], x[1], x[2], v[0], v[1], v[2]},
                                                {adj_x[0], adj_x[1], adj_x[2], adj_v[0], adj_v[1], adj_v[2]}, 1e-9);
    worst = std::max(worst, err);
  }
  std::printf("    adj_contact_force (adj_x, adj_v): %d points, max relative error %.3g\n", tested, worst);
  CHECK(tested >= 100);
  CHECK(worst < 1e-6);
}

// Leaky gradient: outside the surface the adjoint is alpha k_n (w . n) grad phi.
TEST(adj_contact_force_leak) {
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0.25;
  const Vec3 x(0.0113, 0.0217, 0.0431);  // not on a cell face
  Vec3 gr;
  const double d = sdf_eval(g, x, gr, nullptr);
  CHECK(d > 0);
  const Vec3 w(0.3, -0.2, 0.9);
  Vec3 ax = Vec3::Zero(), av = Vec3::Zero();
  adj_contact_force(g, P, x, Vec3(0.1, 0, 0), ax, &av, w);
  // FD of phi gives grad phi independently.
  std::vector<double> fd(3);
  const double eps = 1e-7;
  for (int k = 0; k < 3; ++k) {
    Vec3 xp = x, xm = x;
    xp[k] += eps;
    xm[k] -= eps;
    Vec3 t;
    fd[k] = (sdf_eval(g, xp, t, nullptr) - sdf_eval(g, xm, t, nullptr)) / (2 * eps);
  }
  const Vec3 gfd(fd[0], fd[1], fd[2]);
  const Vec3 expect = P.alpha * P.k_n * w.dot(gfd.normalized()) * gfd;
  CHECK_MSG((ax - expect).norm() <= 1e-6 * expect.norm(), std::to_string(ax.norm()) + " vs " + std::to_string(expect.norm()) + " d " + std::to_string(d));
  CHECK(av.norm() == 0);
  P.alpha = 0;
  Vec3 ax0 = Vec3::Zero();
  adj_contact_force(g, P, x, Vec3(0.1, 0, 0), ax0, nullptr, w);
  CHECK(ax0.norm() == 0);
}

TEST_MAIN("contact")
