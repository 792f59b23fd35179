// The kinematic tree of a hand from a URDF: checks of the link/joint graph, the links of
// the subtree below base_link in breadth-first order, its dofs, and mimic joints resolved
// to the dof that drives them.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

// Name -> index of the URDF's links and joints (file order). Throws
// GRASPD_ERR_INVALID_MODEL when a name is defined twice or a joint names a link that does
// not exist (checked per joint in file order: its name, its parent, its child).
struct UrdfIndex {
  explicit UrdfIndex(const UrdfModel& urdf);
  std::map<std::string, int> link, joint;
};

// Where a joint's value comes from: value(joint) = multiplier * value(driver) + offset,
// driver the first joint of its mimic chain that mimics no other (itself when it is no mimic).
struct MimicDriver {
  int driver = -1;  // URDF joint index
  double multiplier = 1, offset = 0;
};

// Follows joint j's mimic chain, composing the affine maps. Throws GRASPD_ERR_INVALID_MODEL
// when a mimicked joint does not exist, the chain is a cycle, or it reaches a fixed joint.
MimicDriver resolve_mimic(const UrdfModel& urdf, const UrdfIndex& index, int j);

// Fills h's name, link_names, link_parent, joints and dof_* with the tree below base_link
// (empty: the URDF's single root); returns the URDF link index of each hand link (nl).
// Throws GRASPD_ERR_INVALID_MODEL for a graph that is not one tree (unknown links, a link
// with two parents, a cycle, several roots), an unknown base_link, or a mimic joint whose
// driver is outside the subtree.
std::vector<int> build_hand_tree(const UrdfModel& urdf, const std::string& base_link, HandModel& h);

}  // namespace graspd
