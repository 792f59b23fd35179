// The object's dynamics in the simulation metric: mass properties of a box, the Euler step
// (adj_euler_step) and adj_grasp_metric against central finite differences.
#include <algorithm>
#include <cstdio>

#include "check.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "contact/euler_step.hpp"
#include "contact/grasp_metric.hpp"
#include "contact/hand_contact.hpp"
#include "mesh/mass_properties.hpp"
#include "contact_fixtures.hpp"

using namespace graspd;

TEST(mass_properties_of_a_box) {
  TriMesh box = make_box(Vec3(0.06, 0.04, 0.02));
  const Mat3 R = rpy_to_matrix(0.3, -0.5, 1.2);
  box.transform(Pose{R, Vec3(0.1, -0.2, 0.05)});
  const MassProperties mp = mass_properties(box, 1000.0);
  const double m = 1000.0 * 0.06 * 0.04 * 0.02;
  CHECK_NEAR(mp.volume, 0.06 * 0.04 * 0.02, 1e-15);
  CHECK_NEAR(mp.mass, m, 1e-12);
  CHECK((mp.com - Vec3(0.1, -0.2, 0.05)).norm() < 1e-14);
  Mat3 I0 = Mat3::Zero();  // box axes
  I0(0, 0) = m / 12 * (0.04 * 0.04 + 0.02 * 0.02);
  I0(1, 1) = m / 12 * (0.06 * 0.06 + 0.02 * 0.02);
  I0(2, 2) = m / 12 * (0.06 * 0.06 + 0.04 * 0.04);
  CHECK((mp.inertia - R * I0 * R.transpose()).norm() < 1e-12 * I0.norm() + 1e-15);
  TriMesh inward = make_box(Vec3(0.1, 0.1, 0.1));
  for (auto& f : inward.faces) std::swap(f[1], f[2]);
  bool threw = false;
  try {
    mass_properties(inward, 1000.0);
  } catch (const Error& e) {
    threw = e.status() == GRASPD_ERR_INVALID_MESH;
  }
  CHECK(threw);
}

// The object's Euler step and speed (contact/euler_step.hpp): adjoints against central
// differences of L = speed(step(F, T)) + a . v1 + b . w1 at random inputs, and the LDLT solve
// against the explicit inverse.
TEST(adj_euler_step) {
  Rng rng(123);
  double worst = 0, worst_inv = 0;
  for (int trial = 0; trial < 20; ++trial) {
    auto r3 = [&](double s) { return Vec3(s * (rng.uniform() - 0.5), s * (rng.uniform() - 0.5), s * (rng.uniform() - 0.5)); };
    Mat3 Q = Eigen::Quaterniond(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5)
                 .normalized()
                 .toRotationMatrix();
    const Vec3 d(1e-4 * (1 + rng.uniform()), 2e-4 * (1 + rng.uniform()), 3e-4 * (1 + rng.uniform()));
    const Mat3 inertia = Q * d.asDiagonal() * Q.transpose();  // [kg m^2], SPD
    const InertiaSolver I(inertia);
    const double dt = 1e-3 * (1 + rng.uniform()), mass = 0.1 + rng.uniform(), length = 0.02 + 0.05 * rng.uniform();
    const Vec3 g = r3(20), v = r3(0.1), w = r3(2), a = r3(1), b = r3(1);
    auto L = [&](const std::vector<double>& x) {
      const EulerStep s = euler_step(dt, mass, g, I, v, w, Vec3(x[0], x[1], x[2]), Vec3(x[3], x[4], x[5]));
      return object_speed(length, s) + a.dot(s.v1) + b.dot(s.w1);
    };
    const std::vector<double> x = {10 * (rng.uniform() - 0.5), 10 * (rng.uniform() - 0.5), 10 * (rng.uniform() - 0.5),
                                   0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5)};
    const Vec3 F(x[0], x[1], x[2]), T(x[3], x[4], x[5]);
    const EulerStep s = euler_step(dt, mass, g, I, v, w, F, T);
    const double speed = object_speed(length, s);
    // adj_v1, adj_w1: a, b from the linear terms, plus the speed's (adj_object_speed).
    Vec3 adj_v1 = a, adj_w1 = b, aF = Vec3::Zero(), aT = Vec3::Zero();
    adj_object_speed(length, s, speed, 1.0, adj_v1, adj_w1);
    adj_euler_step(dt, mass, I, adj_v1, adj_w1, aF, aT);
    const std::vector<double> an = {aF.x(), aF.y(), aF.z(), aT.x(), aT.y(), aT.z()};
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-6));
    const Vec3 w1_inv = w + dt * (inertia.inverse() * T);
    worst_inv = std::max(worst_inv, (s.w1 - w1_inv).norm() / s.w1.norm());
  }
  std::printf("    adj_euler_step + adj_object_speed: max relative error %.3g; LDLT vs inverse %.3g\n", worst,
              worst_inv);
  CHECK(worst < 1e-7);
  CHECK(worst_inv < 1e-13);
  // At rest the norm has no gradient: nothing accumulates.
  const EulerStep rest{Vec3::Zero(), Vec3::Zero()};
  Vec3 av = Vec3::Zero(), aw = Vec3::Zero();
  adj_object_speed(0.05, rest, object_speed(0.05, rest), 1.0, av, aw);
  CHECK(av.isZero(0) && aw.isZero(0));
}

// adj_grasp_metric (through adj_hand_contact) against finite differences, alpha = 0.
TEST(adj_grasp_metric) {
  auto h = finger(400);
  const SdfGrid& g = object_grid();
  ContactParams P;
  P.alpha = 0;
  P.r = 0.004;
  SimParams S;
  const MassProperties mp = mass_properties(make_sphere(0.04, 3), 400.0);
  S.mass = mp.mass;
  S.com = mp.com;
  S.inertia = mp.inertia;
  S.gravity = Vec3(0, 0, -9.8);
  S.initial = {0, 0, 0, 0, 0, 0, 0.01, 0.01, 0.01, 0, 0, 0, -0.01, -0.01, -0.01, 0.3, -0.2, 0.1};
  const int nd = h->num_dofs();
  Rng rng(51);
  HandWork w;
  double worst = 0;
  int tried = 0;
  for (int trial = 0; trial < 12 && tried < 5; ++trial) {
    std::vector<double> x = {0.005 * (rng.uniform() - 0.5), 0.005 * (rng.uniform() - 0.5), 0.052 + 0.004 * rng.uniform(),
                             1.0 + 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.05};
    for (int d = 0; d < nd; ++d) x.push_back(0.5 * (rng.uniform() - 0.5));
    if (!touches_away_from_kink(*h, g, P, x, nullptr)) continue;
    ++tried;
    auto L = [&](const std::vector<double>& v) {
      HandWork ww;
      return grasp_metric(*h, g, P, S, v.data(), v.data() + 7, nullptr, ww);
    };
    std::vector<double> an(7 + nd, 0.0);
    adj_grasp_metric(*h, g, P, S, x.data(), x.data() + 7, an.data(), an.data() + 7, 1.0, w);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-9));
  }
  std::printf("    adj_grasp_metric: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-6);
}

TEST_MAIN("grasp_metric")
