// Pre-grasp and squeeze poses of a grasp (docs/method.md#pre-grasp-and-squeeze): how a
// position-controlled hand closes onto the object. Each finger (the closing dofs that move
// the same links, HandInference::close_sign) opens part of the way from the grasp toward its
// opening limits until none of its contact points is inside the object; the squeeze moves
// every closing dof the other way by a fixed share of that way, and each finger at least far
// enough that its contact points travel squeeze_travel, so position targets press.
#pragma once
#include <vector>

#include "kinematics/hand_model.hpp"
#include "sdf/grid.hpp"

namespace graspd {

struct ApproachOptions {
  double open_min = 0.05;   // smallest share of the way to the opening limits a finger opens
  double open_step = 0.05;  // the shares tried: open_min, open_min + step, ..., 1
  double clearance = 0.0;   // [m] a finger's smallest signed distance must reach this
  double squeeze = 0.4;     // squeeze = grasp - squeeze (way to the opening limits), clamped
  double squeeze_travel = 0.02;  // [m] each finger's squeeze (squeeze > 0) moves its contact points at least this far
};

struct Approach {
  std::vector<double> pregrasp, squeeze;  // (nd) [rad or m]
  double open_fraction = 0;               // the largest share any finger opened
  double depth_pregrasp = 0;              // [m] >= 0: deepest finger contact point inside the object
  double depth_grasp = 0;                 // [m] >= 0: the same points at the grasp
};

// The "way" of a closing dof j from q_j: to its opening limit (the lower one when closing raises
// q), or a quarter turn (revolute) / 5 cm (prismatic) beyond q_j when that side is unbounded.
// Fingers: closing dofs grouped when one link is moved by both. base (7): root pose in the
// object frame, position + quaternion (x, y, z, w); q (nd) the grasp; close_sign (nd) as in
// HandInference. A finger that no share clears opens fully (share 1). Squeeze: the share rule,
// unless a finger's contact points then travel less than squeeze_travel from the grasp; that
// finger's closing dofs then move together toward their closing limits (each by the same share
// of its remaining range: a quarter turn or 5 cm where unbounded) until its points travel
// squeeze_travel, or to the limits (kept only where that goes farther than the share; a finger
// without contact points keeps the share).
Approach grasp_approach(const HandModel& h, const SdfGrid& g, const std::vector<int>& close_sign,
                        const double* base, const double* q, const ApproachOptions& o);

}  // namespace graspd
