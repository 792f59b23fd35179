// Fixtures shared by the contact tests (test_contact, test_contact_block, test_hand_contact,
// test_grasp_metric): the object, random vectors, a small finger hand and its good
// finite-difference configurations.
#pragma once
#include <cmath>
#include <memory>
#include <vector>

#include "common/rng.hpp"
#include "contact/hand_contact.hpp"
#include "kinematics/hand_model.hpp"
#include "kinematics/urdf.hpp"
#include "mesh/mesh.hpp"
#include "sdf/grid.hpp"

namespace graspd {

static const SdfGrid& object_grid() {
  static const SdfGrid g = build_sdf(make_sphere(0.04, 3), 40, 0.01);
  return g;
}

static Vec3 rand_vec(Rng& rng, double s) {
  return Vec3((2 * rng.uniform() - 1) * s, (2 * rng.uniform() - 1) * s, (2 * rng.uniform() - 1) * s);
}

static const char* kFinger = R"(<robot name="finger">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.06 0.06 0.02"/></geometry></collision></link>
  <link name="p1"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.015 0.015 0.04"/></geometry></collision></link>
  <link name="p2"><collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision></link>
  <link name="p3"><collision><origin xyz="0 0 0.01"/><geometry><sphere radius="0.009"/></geometry></collision></link>
  <link name="s"><collision><geometry><box size="0.01 0.03 0.01"/></geometry></collision></link>
  <joint name="a" type="revolute"><parent link="palm"/><child link="p1"/><origin xyz="0.02 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/></joint>
  <joint name="b" type="revolute"><parent link="p1"/><child link="p2"/><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/></joint>
  <joint name="c" type="revolute"><parent link="p2"/><child link="p3"/><origin xyz="0 0 0.03"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/>
    <mimic joint="b" multiplier="0.8"/></joint>
  <joint name="d" type="prismatic"><parent link="palm"/><child link="s"/><origin xyz="-0.02 0 0.01"/><axis xyz="1 0 0"/><limit lower="-0.01" upper="0.02"/></joint>
</robot>)";

static std::unique_ptr<HandModel> finger(int64_t n) {
  HandOptions o;
  o.n_points = n;
  o.link_sdf_resolution = 16;
  return build_hand(parse_urdf(kFinger, "finger.urdf"), "", o);
}

// Whether a configuration is a good finite-difference point: at least 5 points touch
// and none sits within 1e-6 m of the kink of min(d, 0).
static bool touches_away_from_kink(const HandModel& h, const SdfGrid& g, const ContactParams& P,
                                   const std::vector<double>& x, const double* twist) {
  std::vector<double> phi(h.num_points());
  HandWork w;
  hand_contact(h, g, P, x.data(), x.data() + 7, twist, nullptr, nullptr, phi.data(), w);
  int inside = 0;
  for (double p : phi) {
    inside += p < 0;
    if (std::abs(p) < 1e-6) return false;
  }
  return inside >= 5;
}

}  // namespace graspd
