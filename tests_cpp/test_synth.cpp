// The synthesis objective (grasp_energy) against central finite differences, the hand
// frame defaults and hand-spec errors, and the optimiser's independence of batch and
// thread count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "check.hpp"
#include "common/error.hpp"
#include "common/parallel.hpp"
#include "common/rng.hpp"
#include "mesh/mass_properties.hpp"
#include "kinematics/fk.hpp"
#include "synth/approach.hpp"
#include "synth/relaxed_kernel.hpp"
#include "synth/hand_infer.hpp"
#include "synth/synthesize.hpp"
#include "synth/terms.hpp"

using namespace graspd;

static const TriMesh& sphere_mesh() {
  static const TriMesh m = make_sphere(0.04, 3);
  return m;
}
static const SdfGrid& object_grid() {
  static const SdfGrid g = build_sdf(sphere_mesh(), 40, 0.01);
  return g;
}

static const char* kFinger = R"(<robot name="finger">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="p1"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.015 0.015 0.04"/></geometry></collision></link>
  <link name="p2"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="p3"><collision><origin xyz="0 0 0.01"/><geometry><sphere radius="0.009"/></geometry></collision></link>
  <link name="t1"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.015 0.015 0.04"/></geometry></collision></link>
  <joint name="a" type="revolute"><parent link="palm"/><child link="p1"/><origin xyz="0.02 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.5"/></joint>
  <joint name="b" type="revolute"><parent link="p1"/><child link="p2"/><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5"/></joint>
  <joint name="c" type="revolute"><parent link="p2"/><child link="p3"/><origin xyz="0 0 0.03"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5"/>
    <mimic joint="b" multiplier="0.8"/></joint>
  <joint name="t" type="revolute"><parent link="palm"/><child link="t1"/><origin xyz="-0.02 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="0.2"/></joint>
</robot>)";

static std::unique_ptr<HandModel> finger(int64_t n) {
  HandOptions o;
  o.n_points = n;
  o.link_sdf_resolution = 16;
  return build_hand(parse_urdf(kFinger, "finger.urdf"), "", o);
}

static EnergySetup setup(bool relaxed) {
  EnergySetup s;
  s.contact.alpha = 0;  // the exact gradient; the leak is checked in test_contact
  s.contact.r = 0.004;
  const MassProperties mp = mass_properties(sphere_mesh(), 400.0);
  s.sim.mass = mp.mass;
  s.sim.com = mp.com + Vec3(0.003, -0.002, 0.001);
  s.sim.inertia = mp.inertia;
  s.sim.gravity = Vec3(0, 0, -9.8);
  // At rest, the paper's diagonal pair, a spinning pair (one friction evaluation each pair)
  // and a spin without its opposite (the general path).
  s.sim.initial = {0, 0, 0, 0, 0, 0, 0.01, 0.01, 0.01, 0, 0, 0, -0.01, -0.01, -0.01, 0, 0, 0,
                   0.004, -0.01, 0.002, 0.3, -0.2, 0.1, -0.004, 0.01, -0.002, -0.3, 0.2, -0.1,
                   0, 0, 0.003, 0.1, 0.4, 0};
  s.relaxed = relaxed;
  s.finish();
  return s;
}

// A configuration with the fingers over the sphere, many points touching.
static std::vector<double> random_params(const HandModel& h, const EnergySetup& s, Rng& rng) {
  std::vector<double> x = {0.005 * (rng.uniform() - 0.5), 0.005 * (rng.uniform() - 0.5), 0.052 + 0.004 * rng.uniform(),
                           1.0 + 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5),
                           0.05};
  for (int d = 0; d < h.num_dofs(); ++d)
    x.push_back(h.dof_lower[d] - 0.1 + (h.dof_upper[d] - h.dof_lower[d] + 0.2) * rng.uniform());  // some outside
  if (s.relaxed)
    for (int i = 0; i < h.num_points(); ++i) x.push_back(rng.uniform() < 0.2 ? 0.0 : 0.01 * rng.uniform());
  return x;
}

// sum_k w[k] terms[k] at x, evaluated in a fresh work space: the objective the gradient of
// grasp_energy differentiates, for central differences.
static double weighted_energy(const HandModel& h, const SdfGrid& g, const EnergySetup& s, const std::vector<double>& x,
                              const double* w, Simd simd = Simd::kAuto) {
  EnergyWork work;
  work.simd = simd;
  double t[kNumTerms];
  grasp_energy(h, g, s, x.data(), w, nullptr, t, nullptr, work);
  double sum = 0;
  for (int k = 0; k < kNumTerms; ++k) sum += w[k] * t[k];
  return sum;
}

static void check_energy_gradient(bool relaxed, bool lanes) {
  const Simd simd = lanes ? Simd::kAuto : Simd::kScalar;
  auto h = finger(300);
  const SdfGrid& g = object_grid();
  const EnergySetup s = setup(relaxed);
  Rng rng(relaxed ? 71 : 72);
  double worst = 0;
  int tried = 0;
  for (int trial = 0; trial < 8; ++trial) {
    std::vector<double> x = random_params(*h, s, rng);
    double w[kNumTerms];
    for (double& v : w) v = 0.2 + rng.uniform();
    EnergyWork work;
    work.simd = simd;
    double terms[kNumTerms];
    std::vector<double> an(x.size());
    grasp_energy(*h, g, s, x.data(), w, nullptr, terms, an.data(), work);
    if (relaxed ? !(terms[kTermPhys] > 0 && terms[kTermTask] > 0) : !(terms[kTermGrasp] > 0)) continue;
    if (!(terms[kTermInter] > 0) && trial < 4) continue;  // want self-collision active in some
    ++tried;
    auto L = [&](const std::vector<double>& v) { return weighted_energy(*h, g, s, v, w, simd); };
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-9));
  }
  std::printf("    grasp_energy (%s, %s point loops): %d configurations, max relative error %.3g\n",
              relaxed ? "relaxed" : "L_grasp", relaxed_kernel_uses_avx2(simd) ? "AVX2" : "scalar", tried, worst);
  CHECK(tried >= 3);
  CHECK(worst < 1e-5);
}

TEST(energy_gradient_relaxed) {
  check_energy_gradient(true, true);
  check_energy_gradient(true, false);  // the one-lane path of CPUs without AVX2
}
TEST(energy_gradient_without_relaxation) { check_energy_gradient(false, true); }

// Each term's adjoint on its own (one weight 1, the rest 0), against central differences:
// adj_range_loss, adj_limit_loss, adj_inter_loss, adj_grasp_loss, and the relaxed pair
// adj_task_loss / adj_phys_loss, whose kernel adjoints adj_relaxed_contact -> adj_relaxed_sums
// (adj_relaxed_sums_avx2 or adj_relaxed_sums_lanes in one lane, by Simd) take them back to
// lambda and the points; adj_lam is checked with the rest of the parameters.
TEST(each_term_adjoint_alone) {
  auto h = finger(300);
  const SdfGrid& g = object_grid();
  for (Simd simd : {Simd::kAuto, Simd::kScalar})
    for (bool relaxed : {true, false}) {
      const EnergySetup s = setup(relaxed);
      const int terms_here[] = {kTermTask, kTermPhys, kTermRange, kTermLimit, kTermInter, kTermGrasp};
      for (int k : terms_here) {
        if (!relaxed && (k == kTermTask || k == kTermPhys)) continue;
        Rng rng(100 + k + (relaxed ? 0 : 10));
        double w[kNumTerms] = {0, 0, 0, 0, 0, 0};
        w[k] = 1;
        double worst = 0;
        int tried = 0;
        for (int trial = 0; trial < 40 && tried < 3; ++trial) {
          std::vector<double> x = random_params(*h, s, rng);
          if (k == kTermInter) {  // finger and thumb tilted into each other (past their limits)
            x[7 + 0] = -0.9 - 0.4 * rng.uniform();
            x[7 + 2] = 0.9 + 0.4 * rng.uniform();
          }
          EnergyWork work;
          work.simd = simd;
          double t[kNumTerms];
          std::vector<double> an(x.size());
          grasp_energy(*h, g, s, x.data(), w, nullptr, t, an.data(), work);
          if (!(t[k] > 0)) continue;  // a term at 0 has no gradient to check
          ++tried;
          auto L = [&](const std::vector<double>& v) { return weighted_energy(*h, g, s, v, w, simd); };  // = term k
          worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-9));
        }
        std::printf("    adjoint of %s alone (%s, %s): %d configurations, max relative error %.3g\n", term_name(k),
                    relaxed ? "relaxed" : "L_grasp", relaxed_kernel_uses_avx2(simd) ? "AVX2" : "one lane", tried, worst);
        CHECK(tried >= 2);
        CHECK(worst < 1e-5);
      }
    }
}

// The AVX2 point loops against the one-lane ones (same math, other rounding: FMA and sums
// in four lanes), and an evaluation with a warm corner cache (from another configuration)
// against one with a fresh work space: bitwise equal.
TEST(energy_lanes_match_scalar_and_cache) {
  auto h = finger(301);  // not a multiple of 4: padding in use
  const SdfGrid& g = object_grid();
  EnergySetup s = setup(true);
  Rng rng(91);
  const int n = energy_num_params(*h, s);
  double worst_t = 0, worst_g = 0;
  int cache_mismatch = 0;
  EnergyWork warm;
  for (int trial = 0; trial < 8; ++trial) {
    s.contact.k_f = trial < 6 ? 1e8 : 0.0;  // k_f = 0: no friction below the cap, lambda = 0 alike
    const std::vector<double> x = random_params(*h, s, rng);
    double w[kNumTerms], t1[kNumTerms], t2[kNumTerms], t3[kNumTerms];
    for (double& v : w) v = 0.2 + rng.uniform();
    std::vector<double> g1(n), g2(n), g3(n);
    EnergyWork a, b;
    b.simd = Simd::kScalar;
    grasp_energy(*h, g, s, x.data(), w, nullptr, t1, g1.data(), a);
    grasp_energy(*h, g, s, x.data(), w, nullptr, t3, g3.data(), warm);  // cache from the last trial
    grasp_energy(*h, g, s, x.data(), w, nullptr, t2, g2.data(), b);
    double gmax = 0;
    for (int i = 0; i < n; ++i) gmax = std::max(gmax, std::abs(g2[i]));
    for (int k = 0; k < kNumTerms; ++k) {
      worst_t = std::max(worst_t, std::abs(t1[k] - t2[k]) / std::max(std::abs(t2[k]), 1e-300));
      cache_mismatch += t1[k] != t3[k];
    }
    for (int i = 0; i < n; ++i) {
      worst_g = std::max(worst_g, std::abs(g1[i] - g2[i]) / gmax);
      cache_mismatch += g1[i] != g3[i];
    }
  }
  std::printf("    lanes (%s) vs one lane: terms %.3g, gradient %.3g relative; warm cache: %d values differ\n",
              relaxed_kernel_uses_avx2() ? "AVX2" : "scalar", worst_t, worst_g, cache_mismatch);
  CHECK(worst_t < 1e-12);
  CHECK(worst_g < 1e-10);
  CHECK(cache_mismatch == 0);
}

TEST(energy_terms_known_values) {
  // lambda = 0: prescribed forces vanish, every simulation keeps its initial speed.
  auto h = finger(100);
  EnergySetup s = setup(true);
  s.sim.gravity = Vec3::Zero();
  s.finish();
  std::vector<double> x(energy_num_params(*h, s), 0.0);
  x[2] = 0.3;  // far above the sphere: no contact
  x[6] = 1;
  for (int d = 0; d < h->num_dofs(); ++d) x[7 + d] = 0.5 * (h->dof_lower[d] + h->dof_upper[d]);
  EnergyWork w;
  double t[kNumTerms];
  grasp_energy(*h, object_grid(), s, x.data(), nullptr, nullptr, t, nullptr, w);
  double mean = 0;
  for (int m = 0; m < s.sim.num_sims(); ++m) {
    const double* u = s.sim.initial.data() + 6 * m;
    mean += std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] +
                      s.sim.length * s.sim.length * (u[3] * u[3] + u[4] * u[4] + u[5] * u[5]));
  }
  mean /= s.sim.num_sims();
  CHECK_NEAR(t[kTermTask], mean / s.v_ref, 1e-12);
  CHECK_NEAR(t[kTermPhys], 0.0, 0.0);
  CHECK_NEAR(t[kTermRange], 0.0, 1e-15);
  CHECK_NEAR(t[kTermLimit], 0.0, 0.0);
  // Joint 0 beyond its upper limit by 0.3: the limit term is exactly that.
  x[7] = h->dof_upper[0] + 0.3;
  grasp_energy(*h, object_grid(), s, x.data(), nullptr, nullptr, t, nullptr, w);
  CHECK_NEAR(t[kTermLimit], 0.3, 1e-12);
}

TEST(default_hand_frame) {
  auto h = finger(300);
  const HandFrame f = default_hand_frame(*h);
  CHECK(h->link_names[f.palm_link] == "palm");
  // A finger (+x) and a thumb (-x), both along +z, that close toward each other: a pinch
  // gripper (hand_infer.hpp), which approaches along them, the palm's +z face first.
  const HandInference m = infer_hand(*h);
  CHECK(m.gripper);
  CHECK(f.normal.z() > 0.99);
  CHECK(std::abs(f.finger.x()) > 0.99);
  CHECK(std::abs(f.normal.dot(f.finger)) < 1e-9);
  CHECK(std::abs(f.normal.norm() - 1) < 1e-12);
  CHECK(f.open_q.size() == 3u);
  // a closes toward -0.2 (toward the thumb), t toward 0.2: the pre-shape opens both 10% in
  // from their far limits; b closes toward its upper limit: 10% of [0, 1.5] in from 0.
  CHECK(m.close_sign[0] == -1 && m.close_sign[2] == 1);
  CHECK_NEAR(f.open_q[0], 1.5 - 0.17, 1e-12);
  CHECK_NEAR(f.open_q[2], -1.5 + 0.17, 1e-12);
  CHECK_NEAR(f.open_q[1], 0.15, 1e-15);
  CHECK_NEAR(m.closed_q[0], -0.2, 0.0);
  CHECK(std::abs(f.center.z()) < 0.004);  // on the palm box's +z face
}

TEST(hand_spec_overrides_and_errors) {
  auto h = finger(50);
  HandFrame f = default_hand_frame(*h);
  apply_hand_spec(*h, R"(<graspd_hand_spec><palm link="palm" center="0 0 0.001" normal="0 0 1" finger="1 0 0"/>
    <open_pose><joint name="a" value="0.5"/></open_pose></graspd_hand_spec>)", "spec.xml", f);
  CHECK_NEAR(f.center.z(), 0.001, 1e-15);
  CHECK_NEAR(f.normal.z(), 1.0, 1e-15);
  CHECK_NEAR(f.finger.x(), 1.0, 1e-15);
  CHECK_NEAR(f.open_q[0], 0.5, 0.0);
  auto fails = [&](const char* xml, const char* needle) {
    HandFrame g = default_hand_frame(*h);
    try {
      apply_hand_spec(*h, xml, "spec.xml", g);
    } catch (const Error& e) {
      const bool ok = e.status() == GRASPD_ERR_PARSE && std::string(e.what()).find(needle) != std::string::npos;
      if (!ok) std::printf("    unexpected message: %s\n", e.what());
      return ok;
    }
    return false;
  };
  CHECK(fails("<graspd_hand_spec><palm link=\"nope\"/></graspd_hand_spec>", "'nope' is not in the hand"));
  CHECK(fails("<graspd_hand_spec><open_pose><joint name=\"a\" value=\"9\"/></open_pose></graspd_hand_spec>",
              "outside its limits"));
  CHECK(fails("<graspd_hand_spec><open_pose><joint name=\"zz\" value=\"0\"/></open_pose></graspd_hand_spec>",
              "not a degree of freedom"));
  CHECK(fails("<graspd_hand_spec><palm normal=\"1 0\"/></graspd_hand_spec>", "three numbers"));
  CHECK(fails("<graspd_hand_spec><palm normal=\"0 0 1\" finger=\"0 0 2\"/></graspd_hand_spec>", "parallel"));
  CHECK(fails("<robot/>", "<graspd_hand_spec>"));
  CHECK(fails("<graspd_hand_spec><palm", "spec.xml"));
}

TEST(initialisation_faces_the_object) {
  auto h = finger(300);
  const HandFrame f = default_hand_frame(*h);
  std::vector<double> x(7 + h->num_dofs());
  for (uint64_t seed = 0; seed < 20; ++seed) {
    initial_hand_params(*h, object_grid(), sphere_mesh(), f, 0.1, seed, x.data());
    std::vector<Pose> poses(h->num_links());
    fk_link_poses(*h, x.data(), x.data() + 7, poses.data());
    const Vec3 c = poses[f.palm_link].apply(f.center);
    const Vec3 n = poses[f.palm_link].R * f.normal;
    // Palm centre 10 cm out from a surface point of the r = 4 cm sphere, normal toward it.
    CHECK(std::abs(c.norm() - 0.14) < 0.002);
    CHECK(n.dot(-c.normalized()) > 0.999);
  }
}

// A gripper's initial roll (docs/method.md#initialisation): of kGripperRolls draws, the one whose
// grasp axis crosses the object over the shortest extent; the approach point and the palm
// centre are those of a single roll, whose roll is the first draw.
TEST(gripper_roll_across_the_narrow_side) {
  auto h = finger(300);
  CHECK(infer_hand(*h).gripper);
  const HandFrame f = default_hand_frame(*h);
  const TriMesh bar = make_box(Vec3(0.12, 0.03, 0.05));  // narrowest along y, widest along x
  const SdfGrid g = build_sdf(bar, 40, 0.01);
  const int n = 7 + h->num_dofs();
  std::vector<double> one(static_cast<size_t>(n), 0.0), four(static_cast<size_t>(n), 0.0);
  auto axis_width = [&](const double* x, Vec3* centre) {
    std::vector<Pose> poses(size_t(h->num_links()));
    fk_link_poses(*h, x, x + 7, poses.data());
    const Vec3 axis = poses[size_t(f.palm_link)].R * f.finger;
    if (centre) *centre = poses[size_t(f.palm_link)].apply(f.center);
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3& v : bar.vertices) lo = std::min(lo, v.dot(axis)), hi = std::max(hi, v.dot(axis));
    return hi - lo;
  };
  double sum1 = 0, sum4 = 0;
  int narrower = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    initial_hand_params(*h, g, bar, f, 0.1, seed, one.data(), 1);
    initial_hand_params(*h, g, bar, f, 0.1, seed, four.data(), kGripperRolls);
    Vec3 c1, c4;
    const double w1 = axis_width(one.data(), &c1), w4 = axis_width(four.data(), &c4);
    CHECK(w4 <= w1 + 1e-12);
    CHECK((c1 - c4).norm() < 1e-12);
    narrower += w4 < w1 - 1e-6;
    sum1 += w1, sum4 += w4;
  }
  std::printf("    mean width across the grasp axis: one roll %.4f m, %d rolls %.4f m (%d of 40 narrower)\n", sum1 / 40,
              kGripperRolls, sum4 / 40, narrower);
  CHECK(narrower >= 20);
  CHECK(sum4 < 0.85 * sum1);
}

// A hand with a continuous joint (infinite limits): the range loss leaves it out (it has no
// middle; docs/method.md#losses), every term and the gradient stay finite and the gradient
// matches central differences; the default frame is finite too.
static const char* kSpinner = R"(<robot name="spinner">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="p1"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.015 0.015 0.04"/></geometry></collision></link>
  <link name="p2"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="t1"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.015 0.015 0.04"/></geometry></collision></link>
  <joint name="a" type="revolute"><parent link="palm"/><child link="p1"/><origin xyz="0.02 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.5"/></joint>
  <joint name="spin" type="continuous"><parent link="p1"/><child link="p2"/><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/></joint>
  <joint name="t" type="revolute"><parent link="palm"/><child link="t1"/><origin xyz="-0.02 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="0.2"/></joint>
</robot>)";

// The squeeze's least travel (docs/method.md#pre-grasp-and-squeeze): a finger whose share squeeze
// moves its contact points less than squeeze_travel closes until they travel it, or to its limits;
// travel 0 keeps the share rule; every moved dof moves toward closing and stays in its limits.
TEST(squeeze_least_travel) {
  auto h = finger(300);
  const HandInference inf = infer_hand(*h);
  const SdfGrid& g = object_grid();
  const double base[7] = {0, 0, 0.06, 1, 0, 0, 0};
  const int nd = h->num_dofs();
  std::vector<Pose> poses(size_t(h->num_links()));
  auto travel_of = [&](const std::vector<double>& q0, const std::vector<double>& q1) {
    std::vector<Pose> p1(poses.size());
    fk_link_poses(*h, base, q0.data(), poses.data());
    fk_link_poses(*h, base, q1.data(), p1.data());
    double m = 0;
    for (int l = 0; l < h->num_links(); ++l)
      for (int i = h->link_point_begin[size_t(l)]; i < h->link_point_begin[size_t(l) + 1]; ++i)
        m = std::max(m, (link_point(p1[size_t(l)], h->point_local[size_t(i)]) -
                         link_point(poses[size_t(l)], h->point_local[size_t(i)])).norm());
    return m;
  };
  int closing = 0;
  for (int j = 0; j < nd; ++j) closing += inf.close_sign[size_t(j)] != 0;
  CHECK(closing >= 2);
  Rng rng(5);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<double> q(static_cast<size_t>(nd));
    for (int j = 0; j < nd; ++j) {
      // near the opening limit: the share of the way is small
      const double open = inf.close_sign[size_t(j)] > 0 ? h->dof_lower[size_t(j)] : h->dof_upper[size_t(j)];
      const double close = inf.close_sign[size_t(j)] > 0 ? h->dof_upper[size_t(j)] : h->dof_lower[size_t(j)];
      q[size_t(j)] = inf.close_sign[size_t(j)] ? open + (0.02 + 0.05 * rng.uniform()) * (close - open)
                                               : 0.5 * (h->dof_lower[size_t(j)] + h->dof_upper[size_t(j)]);
    }
    ApproachOptions o;
    o.squeeze_travel = 0;
    const Approach share = grasp_approach(*h, g, inf.close_sign, base, q.data(), o);
    o.squeeze_travel = 0.02;
    const Approach a = grasp_approach(*h, g, inf.close_sign, base, q.data(), o);
    for (int j = 0; j < nd; ++j) {
      CHECK(a.pregrasp[size_t(j)] == share.pregrasp[size_t(j)]);
      CHECK(a.squeeze[size_t(j)] >= h->dof_lower[size_t(j)] && a.squeeze[size_t(j)] <= h->dof_upper[size_t(j)]);
      if (a.squeeze[size_t(j)] != q[size_t(j)])
        CHECK((a.squeeze[size_t(j)] - q[size_t(j)]) * inf.close_sign[size_t(j)] > 0);
      if (!inf.close_sign[size_t(j)]) CHECK(a.squeeze[size_t(j)] == q[size_t(j)]);
    }
    // Far from the closing limits, the squeeze moves the points 2 cm (the share alone: less).
    const double t = travel_of(q, a.squeeze);
    CHECK(t >= 0.02 - 1e-6);
    CHECK(travel_of(q, share.squeeze) < t);
    o.squeeze = 0;  // no squeeze at all
    const Approach none = grasp_approach(*h, g, inf.close_sign, base, q.data(), o);
    for (int j = 0; j < nd; ++j) CHECK(none.squeeze[size_t(j)] == q[size_t(j)]);
  }
}

TEST(energy_with_a_continuous_joint) {
  HandOptions ho;
  ho.n_points = 200;
  ho.link_sdf_resolution = 16;
  auto h = build_hand(parse_urdf(kSpinner, "spinner.urdf"), "", ho);
  CHECK(h->num_dofs() == 3);
  CHECK(!std::isfinite(h->dof_lower[1]) && !std::isfinite(h->dof_upper[1]));
  const SdfGrid& g = object_grid();
  Rng rng(17);
  int tried = 0;
  double worst = 0;
  for (int relaxed = 0; relaxed < 2; ++relaxed) {
    const EnergySetup s = setup(relaxed == 1);
    for (int trial = 0; trial < 4; ++trial) {
      std::vector<double> x = {0.005 * (rng.uniform() - 0.5), 0.005 * (rng.uniform() - 0.5), 0.05 + 0.004 * rng.uniform(),
                               1.0, 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5), 0.05};
      x.push_back(-0.3 + 2.0 * rng.uniform());  // a: sometimes outside its limits
      x.push_back(-4.0 + 8.0 * rng.uniform());  // spin: any angle
      x.push_back(-1.7 + 2.0 * rng.uniform());
      if (s.relaxed)
        for (int i = 0; i < h->num_points(); ++i) x.push_back(rng.uniform() < 0.2 ? 0.0 : 0.01 * rng.uniform());
      double w[kNumTerms];
      for (double& v : w) v = 0.2 + rng.uniform();
      EnergyWork work;
      double terms[kNumTerms];
      std::vector<double> an(x.size());
      grasp_energy(*h, g, s, x.data(), w, nullptr, terms, an.data(), work);
      CHECK(all_finite(terms, kNumTerms));
      CHECK(all_finite(an.data(), int64_t(an.size())));
      // range = distance of the bounded joints a, t from their mid-range; the spin adds nothing.
      const double ra = x[7] - h->dof_mid(0), rt = x[9] - h->dof_mid(2);
      CHECK_NEAR(terms[kTermRange], std::sqrt(ra * ra + rt * rt), 1e-15);
      {  // the range term alone: no gradient along the spin
        const double wr[kNumTerms] = {0, 0, 1, 0, 0, 0};
        std::vector<double> gr(x.size());
        EnergyWork wk;
        double tr[kNumTerms];
        grasp_energy(*h, g, s, x.data(), wr, nullptr, tr, gr.data(), wk);
        CHECK_NEAR(gr[8], 0.0, 0.0);
        CHECK_NEAR(gr[7], ra / terms[kTermRange], 1e-12);
      }
      auto L = [&](const std::vector<double>& v) { return weighted_energy(*h, g, s, v, w); };
      worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-9));
      ++tried;
    }
  }
  std::printf("    continuous joint: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(worst < 1e-5);
  const HandFrame f = default_hand_frame(*h);
  CHECK(f.open_q.size() == 3u && all_finite(f.open_q.data(), 3));
  CHECK(f.normal.allFinite() && f.finger.allFinite() && f.center.allFinite());
}

// graspd_set_num_threads's default is per calling thread.
TEST(thread_count_default_is_per_thread) {
  set_num_threads(3);
  int seen_there = -1, set_there = -1;
  std::thread t([&] {
    seen_there = num_threads(0) == 3 ? 3 : 0;  // a fresh thread: the OpenMP default, not 3
    set_num_threads(5);
    set_there = num_threads();
  });
  t.join();
  CHECK(num_threads() == 3);
  CHECK(set_there == 5);
  CHECK(num_threads(2) == 2);  // a per-call count wins
  set_num_threads(0);
#ifdef _OPENMP
  CHECK(seen_there == (omp_get_max_threads() == 3 ? 3 : 0));
#endif
}

TEST(synthesis_is_independent_of_batch_and_threads) {
  auto h = finger(200);
  const HandFrame f = default_hand_frame(*h);
  EnergySetup s = setup(true);
  s.contact.alpha = 0.1;
  SynthOptions o;
  o.steps = 120;
  o.history_every = 40;
  const uint64_t seeds[3] = {5, 6, 7};
  std::vector<SynthResult> a, b, c, d;
  o.threads = 2;
  synthesize(*h, object_grid(), sphere_mesh(), f, s, o, 3, seeds, a, nullptr);
  o.threads = 1;
  synthesize(*h, object_grid(), sphere_mesh(), f, s, o, 1, seeds + 1, b, nullptr);
  o.threads = 0;  // the calling thread's default
  set_num_threads(3);
  synthesize(*h, object_grid(), sphere_mesh(), f, s, o, 2, seeds, d, nullptr);
  set_num_threads(0);
  CHECK(a[1].params == b[0].params);
  CHECK(a[1].history == b[0].history);
  CHECK(a[1].params == d[1].params && a[0].params == d[0].params);
  CHECK(a[1].history.size() == 3u * size_t(synth_history_row(*h)));
  // The last history row holds the final hand.
  const double* last = a[1].history.data() + 2 * synth_history_row(*h) + 1 + kNumTerms;
  CHECK(std::equal(last, last + 7 + h->num_dofs(), a[1].params.begin()));
  CHECK(a[0].params != a[1].params);
  // Cancelling from the progress callback.
  bool threw = false;
  try {
    synthesize(*h, object_grid(), sphere_mesh(), f, s, o, 2, seeds, c, [](int64_t d, int64_t) { return d < 10; });
  } catch (const Error& e) {
    threw = e.status() == GRASPD_ERR_CANCELLED;
  }
  CHECK(threw);
}

TEST_MAIN("synth")
