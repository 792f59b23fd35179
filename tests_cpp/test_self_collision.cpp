// The self-collision pair rule (build_collision_pairs: pruning at 16 configurations, user
// pairs by name, errors) and the margin of the loss (hand_self_collision_contacts against a
// brute-force sum, adj_hand_self_collision against central differences with a margin).
#include <algorithm>
#include <cstdio>
#include <string>

#include "check.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "contact/hand_contact.hpp"
#include "kinematics/fk.hpp"
#include "kinematics/hand_model.hpp"
#include "sdf/grid.hpp"

using namespace graspd;

// Two two-link fingers whose tips overlap at the rest pose (joints mid-range) and are 2 cm
// apart with the fingers at their lower limits; two knuckle boxes on their own small spin
// joints that overlap by 4 mm in every configuration (design overlap).
static const char* kPinch = R"(<?xml version="1.0"?>
<robot name="pinch">
  <link name="palm"><collision><origin xyz="0 0 0.01"/><geometry><box size="0.06 0.02 0.02"/></geometry></collision></link>
  <link name="pa"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <link name="tip_a"><collision><origin xyz="0 0 0.008"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <link name="pb"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <link name="tip_b"><collision><origin xyz="0 0 0.008"/><geometry><sphere radius="0.008"/></geometry></collision></link>
  <link name="knuckle_a"><collision><origin xyz="0 0 -0.005"/><geometry><box size="0.012 0.01 0.01"/></geometry></collision></link>
  <link name="knuckle_b"><collision><origin xyz="0 0 -0.005"/><geometry><box size="0.012 0.01 0.01"/></geometry></collision></link>
  <joint name="ja" type="revolute"><parent link="palm"/><child link="pa"/><origin xyz="-0.02 0 0.02"/>
    <axis xyz="0 1 0"/><limit lower="0.2" upper="0.8"/></joint>
  <joint name="ta" type="revolute"><parent link="pa"/><child link="tip_a"/><origin xyz="0 0 0.04"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.4"/></joint>
  <joint name="jb" type="revolute"><parent link="palm"/><child link="pb"/><origin xyz="0.02 0 0.02"/>
    <axis xyz="0 1 0"/><limit lower="-0.8" upper="-0.2"/></joint>
  <joint name="tb" type="revolute"><parent link="pb"/><child link="tip_b"/><origin xyz="0 0 0.04"/>
    <axis xyz="0 1 0"/><limit lower="-0.4" upper="0"/></joint>
  <joint name="ka" type="revolute"><parent link="palm"/><child link="knuckle_a"/><origin xyz="-0.004 0 -0.001"/>
    <axis xyz="0 0 1"/><limit lower="-0.1" upper="0.1"/></joint>
  <joint name="kb" type="revolute"><parent link="palm"/><child link="knuckle_b"/><origin xyz="0.004 0 -0.001"/>
    <axis xyz="0 0 1"/><limit lower="-0.1" upper="0.1"/></joint>
</robot>)";

static std::unique_ptr<HandModel> pinch(HandOptions o = {}) {
  if (o.n_points == 3000) o.n_points = 800;
  return build_hand(parse_urdf(kPinch, "pinch"), "", o);
}

static int idx(const HandModel& h, const std::string& n) {
  return int(std::find(h.link_names.begin(), h.link_names.end(), n) - h.link_names.begin());
}

static bool has_pair(const HandModel& h, const std::string& a, const std::string& b) {
  const int ia = idx(h, a), ib = idx(h, b);
  for (const auto& p : h.collision_pairs)
    if ((p.first == ia && p.second == ib) || (p.first == ib && p.second == ia)) return true;
  return false;
}

static std::string build_error(const HandOptions& o) {
  try {
    pinch(o);
  } catch (const Error& e) {
    return std::to_string(int(e.status())) + ":" + e.what();
  }
  return "no error";
}

TEST(pairs_touching_at_rest_are_kept_design_overlaps_dropped) {
  auto h = pinch();
  // The tips overlap at the rest pose: the old rule (drop what touches at rest) lost them.
  const std::vector<double> rest_q = {0.5, 0.2, -0.5, -0.2, 0, 0};
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  HandWork w;
  CHECK(hand_self_collision(*h, 1e3, base, rest_q.data(), w) > 0);
  CHECK(has_pair(*h, "tip_a", "tip_b"));
  CHECK(has_pair(*h, "pa", "pb"));
  // Both directions of a pair where both links have points and an SDF.
  int dirs = 0;
  for (const auto& p : h->collision_pairs) dirs += (p.first == idx(*h, "tip_a") && p.second == idx(*h, "tip_b")) +
                                                    (p.first == idx(*h, "tip_b") && p.second == idx(*h, "tip_a"));
  CHECK(dirs == 2);
  // The knuckles overlap at every configuration: dropped. Parent/child links: never pairs.
  CHECK(!has_pair(*h, "knuckle_a", "knuckle_b"));
  CHECK(!has_pair(*h, "palm", "pa") && !has_pair(*h, "pa", "tip_a"));
  // tip_a and palm are no neighbours (pa lies between) and apart at the rest pose: a pair.
  CHECK(has_pair(*h, "tip_a", "palm"));
}

TEST(user_pairs_by_name) {
  HandOptions o;
  o.extra_collision_pairs = {{"knuckle_b", "knuckle_a"}, {"palm", "pa"}};
  o.remove_collision_pairs = {{"tip_b", "tip_a"}};
  auto h = pinch(o);
  CHECK(has_pair(*h, "knuckle_a", "knuckle_b") && has_pair(*h, "palm", "pa"));
  CHECK(!has_pair(*h, "tip_a", "tip_b"));
  CHECK(has_pair(*h, "pa", "pb"));  // the rest as the rule says
  const size_t n_default = pinch()->collision_pairs.size();
  CHECK(h->collision_pairs.size() == n_default + 4 - 2);
  // Errors name what is wrong.
  HandOptions bad;
  bad.extra_collision_pairs = {{"tip_a", "tip_c"}};
  std::string e = build_error(bad);
  CHECK_MSG(e.find(std::to_string(int(GRASPD_ERR_INVALID_ARGUMENT)) + ":") == 0 && e.find("'tip_c'") != std::string::npos &&
                e.find("extra_collision_pairs") != std::string::npos && e.find("tip_b") != std::string::npos, e);
  bad = HandOptions();
  bad.remove_collision_pairs = {{"nope", "tip_a"}};
  e = build_error(bad);
  CHECK_MSG(e.find("remove_collision_pairs") != std::string::npos && e.find("'nope'") != std::string::npos, e);
  bad = HandOptions();
  bad.extra_collision_pairs = {{"pa", "pa"}};
  CHECK(build_error(bad).find("itself") != std::string::npos);
  bad = HandOptions();
  bad.self_collision_margin = -1e-3;
  CHECK(build_error(bad).find("self_collision_margin") != std::string::npos);
}

// The energy is sum over pairs and points of a with phi_b < m of (k_n (phi_b - m))^2 / 2: the
// broad phase (spheres enlarged by m) loses none of them.
TEST(margin_energy_matches_brute_force) {
  for (double m : {0.0, 3e-3}) {
    HandOptions o;
    o.self_collision_margin = m;
    auto h = pinch(o);
    CHECK(h->self_collision_margin == m);
    Rng rng(7);
    const double k_n = 1e3;
    int touching = 0;
    for (int t = 0; t < 12; ++t) {
      std::vector<double> x = {0.01, -0.02, 0.03, 0.1, -0.2, 0.3, 0.9};
      for (int j = 0; j < h->num_dofs(); ++j)
        x.push_back(h->dof_lower[j] + rng.uniform() * (h->dof_upper[j] - h->dof_lower[j]));
      std::vector<Pose> P(size_t(h->num_links()));
      fk_link_poses(*h, x.data(), x.data() + 7, P.data());
      double brute = 0;
      for (const auto& pr : h->collision_pairs)
        for (int i = h->link_point_begin[pr.first]; i < h->link_point_begin[pr.first + 1]; ++i) {
          Vec3 gr;
          const Vec3 y = P[pr.second].inverse().apply(P[pr.first].apply(h->point_local[i]));
          const double d = sdf_eval(*h->link_sdf[pr.second], y, gr, nullptr) - m;
          if (d < 0) brute += 0.5 * (k_n * d) * (k_n * d);
        }
      const double e = hand_self_collision_contacts(*h, k_n, P.data(), nullptr);
      touching += brute > 0;
      CHECK_NEAR(e, brute, 1e-9 * std::max(1.0, brute));
    }
    CHECK(touching >= 3);
  }
  // A larger margin never lowers the energy (phi - m only falls).
  HandOptions o0, o3;
  o0.self_collision_margin = 0, o3.self_collision_margin = 3e-3;
  auto h0 = pinch(o0), h3 = pinch(o3);
  const std::vector<double> q = {0.4, 0.1, -0.4, -0.1, 0, 0};
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  HandWork w;
  CHECK(hand_self_collision(*h3, 1e3, base, q.data(), w) > hand_self_collision(*h0, 1e3, base, q.data(), w));
}

// adj_hand_self_collision with a 5 mm margin against central differences (double precision,
// random configurations that self-collide, base included).
TEST(adj_hand_self_collision_with_margin) {
  HandOptions o;
  o.self_collision_margin = 5e-3;
  auto h = pinch(o);
  const int nd = h->num_dofs();
  const double k_n = 1e3;
  Rng rng(11);
  double worst = 0;
  int tried = 0;
  HandWork w;
  for (int t = 0; t < 40 && tried < 6; ++t) {
    std::vector<double> x = {0.02, 0.01, -0.03, -0.2, 0.1, 0.3, 0.8};
    for (int j = 0; j < nd; ++j) x.push_back(h->dof_lower[j] + rng.uniform() * (h->dof_upper[j] - h->dof_lower[j]));
    if (hand_self_collision(*h, k_n, x.data(), x.data() + 7, w) <= 0) continue;
    ++tried;
    auto L = [&](const std::vector<double>& v) {
      HandWork ww;
      return hand_self_collision(*h, k_n, v.data(), v.data() + 7, ww);
    };
    std::vector<double> an(7 + size_t(nd), 0.0);
    adj_hand_self_collision(*h, k_n, x.data(), x.data() + 7, an.data(), an.data() + 7, 1.0, w);
    worst = std::max(worst, check::fd_relative_error(L, x, an, 1e-8));
  }
  std::printf("    adj_hand_self_collision, 5 mm margin: %d configurations, max relative error %.3g\n", tried, worst);
  CHECK(tried >= 4);
  CHECK(worst < 1e-5);
}

// A link of two overlapping closed parts (two boxes, 2 cm apart along x, 4 cm each): ray
// parity reads their overlap as outside (a line through both crosses four times), so the link
// SDFs are signed by the winding number (build_link_sdfs); and nodes outside both stay outside.
TEST(link_sdf_of_overlapping_parts_is_inside_their_overlap) {
  const char* urdf = R"(<robot name="two_boxes">
    <link name="block"><collision><geometry><box size="0.04 0.04 0.04"/></geometry></collision>
      <collision><origin xyz="0.02 0 0"/><geometry><box size="0.04 0.04 0.04"/></geometry></collision></link>
    <link name="f"><collision><origin xyz="0 0 0.01"/><geometry><box size="0.01 0.01 0.02"/></geometry></collision></link>
    <joint name="j" type="revolute"><parent link="block"/><child link="f"/><origin xyz="0 0 0.03"/>
      <axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint></robot>)";
  HandOptions o;
  o.n_points = 200;
  auto h = build_hand(parse_urdf(urdf, "two_boxes"), "", o);
  CHECK(h->link_sdf[0] != nullptr);
  const SdfGrid parity = build_sdf(h->link_mesh[0], o.link_sdf_resolution, 0.1 * 0.06);
  Vec3 gr;
  const Vec3 overlap(0.01, 0.0, 0.0), only_first(-0.015, 0.0, 0.0), outside(0.0, 0.0, 0.03);
  std::printf("    overlap: parity %.4f, winding %.4f m\n", sdf_eval(parity, overlap, gr, nullptr),
              sdf_eval(*h->link_sdf[0], overlap, gr, nullptr));
  CHECK(sdf_eval(parity, overlap, gr, nullptr) > 0);  // the defect the winding sign mends
  CHECK(sdf_eval(*h->link_sdf[0], overlap, gr, nullptr) < -0.005);
  CHECK(sdf_eval(*h->link_sdf[0], only_first, gr, nullptr) < -0.002);
  CHECK(sdf_eval(*h->link_sdf[0], outside, gr, nullptr) > 0.005);
}

TEST_MAIN("self_collision")
