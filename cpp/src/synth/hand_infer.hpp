// What a hand is, inferred from its URDF alone (docs/method.md#hand-model): the fingertips and
// their chains, the palm, the side the fingers close toward, each degree of freedom's closing
// direction, an open pre-shape and a closed shape. Synthesis initialises from it; a hand-spec
// may override the palm and the open pose (hand_frame.hpp).
#pragma once
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

enum class DofRole {  // the values of GRASPD_DOF_* in graspd.h
  Close,     // flexes a finger toward the grasp (or moves a gripper jaw): opened in the pre-shape
  Spread,    // turns a finger about the palm normal or its own axis: kept at neutral
  Oppose,    // turns a thumb (a chain pointing away from the fingers) about such an axis
  Inactive,  // moves no fingertip
};

struct HandInference {
  int palm_link = 0;
  std::vector<int> tips;            // fingertip links: links with points, no descendant with points
  std::vector<int> tip_is_finger;   // (tips) 1: points along the finger direction with the majority; 0: a thumb
  bool gripper = false;             // the fingers close toward each other, not over the palm
  Vec3 center = Vec3::Zero();       // [m] palm-link frame, on the palm's inner face
  Vec3 normal = Vec3::UnitX();      // unit, palm-link frame, toward where the fingers close
  Vec3 finger = Vec3::UnitZ();      // unit, orthogonal to normal: palm toward the fingertips
  std::vector<double> neutral_q;    // (nd) 0 clamped into each joint's limits
  std::vector<double> open_q;       // (nd) the open pre-shape [rad or m]
  std::vector<double> closed_q;     // (nd) the closed shape: closing dofs at their closing limit
  std::vector<int> close_sign;      // (nd) +1: closing increases q; -1 decreases it; 0: not a closing dof
  std::vector<DofRole> role;        // (nd)
  double size = 0.1;                // [m] palm centre to the farthest fingertip point, open pose
};

// Deterministic (a fixed sample of 128 configurations); costs a few ms.
HandInference infer_hand(const HandModel& h);

// The hand's contact points at q in the palm link's frame, minus centre [m] (np).
std::vector<Vec3> points_about(const HandModel& h, int palm, const Vec3& centre, const std::vector<double>& q);

// The hand's size [m]: centre to the farthest contact point at q (0.1 without points).
double hand_size(const HandModel& h, int palm, const Vec3& centre, const std::vector<double>& q);

}  // namespace graspd
