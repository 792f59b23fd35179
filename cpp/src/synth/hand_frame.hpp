// What synthesis needs to know about a hand beyond its URDF: the palm (a link, a centre on
// its inner face and the palm normal, in that link's frame) and the open pose. Defaults
// are derived from the kinematics alone (docs/method.md); a small XML hand-spec file may
// override any of them.
#pragma once
#include <string>
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

struct HandFrame {
  int palm_link = 0;
  Vec3 center = Vec3::Zero();      // [m] palm-link frame, on the palm's inner face
  Vec3 normal = Vec3::UnitX();     // unit, palm-link frame, out of the palm (where fingers close)
  Vec3 finger = Vec3::UnitZ();     // unit, orthogonal to normal: from the palm toward the fingertips
  std::vector<double> open_q;      // (nd) [rad or m]
};

// Defaults: the palm, normal, finger direction and open pre-shape of infer_hand
// (hand_infer.hpp, docs/method.md#hand-model).
HandFrame default_hand_frame(const HandModel& h);

// Overrides from a hand-spec XML text (docs/method.md#hand-spec):
//   <graspd_hand_spec>
//     <palm link="palm_link" center="x y z" normal="x y z" finger="x y z"/>
//     <open_pose><joint name="joint_12.0" value="1.4"/></open_pose>
//   </graspd_hand_spec>
// Every attribute and element is optional. Throws GRASPD_ERR_PARSE on bad input.
// Clearance of the automatic approach, as a share of the hand's size.
constexpr double kApproachClearance = 0.25;

// The automatic approach distance [m] (SynthOptions::approach_distance <= 0): the palm centre
// this far out from the surface puts the hand's farthest point along the normal, at the open
// pose, kApproachClearance x its size (palm centre to its farthest point) off the surface.
double auto_approach_distance(const HandModel& h, const HandFrame& f);

void apply_hand_spec(const HandModel& h, const std::string& xml, const std::string& source, HandFrame& f);

}  // namespace graspd
