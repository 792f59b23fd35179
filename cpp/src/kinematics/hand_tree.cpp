#include "kinematics/hand_tree.hpp"

#include "common/error.hpp"

namespace graspd {
namespace {

// The root of the hand: base_link, or the URDF's single root. Checks the graph on the way.
int hand_root(const UrdfModel& urdf, const UrdfIndex& index, const std::string& base_link,
              std::vector<int>& parent_joint, std::vector<std::vector<int>>& child_joints) {
  parent_joint.assign(urdf.links.size(), -1);
  child_joints.assign(urdf.links.size(), {});
  for (size_t j = 0; j < urdf.joints.size(); ++j) {
    const UrdfJoint& J = urdf.joints[j];
    const auto p = index.link.find(J.parent), c = index.link.find(J.child);  // both exist (UrdfIndex)
    if (parent_joint[c->second] >= 0)
      fail(GRASPD_ERR_INVALID_MODEL, "link '", J.child, "' is the child of two joints ('",
           urdf.joints[parent_joint[c->second]].name, "' and '", J.name, "')");
    parent_joint[c->second] = int(j);
    child_joints[p->second].push_back(int(j));
  }
  std::vector<int> roots;
  for (size_t i = 0; i < urdf.links.size(); ++i)
    if (parent_joint[i] < 0) roots.push_back(int(i));
  if (roots.empty()) fail(GRASPD_ERR_INVALID_MODEL, "URDF kinematic graph has a cycle (every link has a parent)");
  // Detect cycles: walk up from every link.
  for (size_t i = 0; i < urdf.links.size(); ++i) {
    int cur = int(i);
    for (size_t steps = 0; parent_joint[cur] >= 0; ++steps) {
      if (steps > urdf.links.size())
        fail(GRASPD_ERR_INVALID_MODEL, "URDF kinematic graph has a cycle through link '", urdf.links[i].name, "'");
      cur = index.link.at(urdf.joints[parent_joint[cur]].parent);
    }
  }
  if (!base_link.empty()) {
    auto it = index.link.find(base_link);
    if (it == index.link.end())
      fail(GRASPD_ERR_INVALID_MODEL, "base_link '", base_link, "' is not a link of the URDF");
    return it->second;
  }
  if (roots.size() > 1)
    fail(GRASPD_ERR_INVALID_MODEL, "URDF has ", roots.size(), " root links ('", urdf.links[roots[0]].name,
         "', '", urdf.links[roots[1]].name, "', ...): it is not one tree");
  return roots[0];
}

}  // namespace

UrdfIndex::UrdfIndex(const UrdfModel& urdf) {
  for (size_t i = 0; i < urdf.links.size(); ++i)
    if (!link.emplace(urdf.links[i].name, int(i)).second)
      fail(GRASPD_ERR_INVALID_MODEL, "URDF defines link '", urdf.links[i].name, "' twice");
  for (size_t j = 0; j < urdf.joints.size(); ++j) {
    const UrdfJoint& J = urdf.joints[j];
    if (!joint.emplace(J.name, int(j)).second) fail(GRASPD_ERR_INVALID_MODEL, "URDF defines joint '", J.name, "' twice");
    if (!link.count(J.parent))
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' names parent link '", J.parent, "', which does not exist");
    if (!link.count(J.child))
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' names child link '", J.child, "', which does not exist");
  }
}

MimicDriver resolve_mimic(const UrdfModel& urdf, const UrdfIndex& index, int j) {
  const UrdfJoint& J = urdf.joints[size_t(j)];
  MimicDriver out;
  int cur = j;
  for (size_t steps = 0; !urdf.joints[size_t(cur)].mimic_joint.empty(); ++steps) {
    const UrdfJoint& C = urdf.joints[size_t(cur)];
    auto it = index.joint.find(C.mimic_joint);
    if (it == index.joint.end())
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", C.name, "' mimics joint '", C.mimic_joint, "', which does not exist");
    if (steps > urdf.joints.size()) fail(GRASPD_ERR_INVALID_MODEL, "mimic joints form a cycle at joint '", J.name, "'");
    out.offset = out.multiplier * C.mimic_offset + out.offset;
    out.multiplier = out.multiplier * C.mimic_multiplier;
    cur = it->second;
    if (urdf.joints[size_t(cur)].type == UrdfJoint::Fixed)
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' mimics fixed joint '", urdf.joints[size_t(cur)].name, "'");
  }
  out.driver = cur;
  return out;
}

std::vector<int> build_hand_tree(const UrdfModel& urdf, const std::string& base_link, HandModel& h) {
  const UrdfIndex index(urdf);
  std::vector<int> parent_joint;
  std::vector<std::vector<int>> child_joints;
  const int root = hand_root(urdf, index, base_link, parent_joint, child_joints);
  h.name = urdf.name;
  // Breadth-first order of the subtree below root.
  std::vector<int> order{root};
  std::vector<int> new_index(urdf.links.size(), -1);
  new_index[size_t(root)] = 0;
  std::vector<int> joint_of_link{-1};
  for (size_t k = 0; k < order.size(); ++k)
    for (int j : child_joints[size_t(order[k])]) {
      const int c = index.link.at(urdf.joints[size_t(j)].child);
      new_index[size_t(c)] = int(order.size());
      order.push_back(c);
      joint_of_link.push_back(j);
    }
  // Dofs: movable non-mimic joints of the subtree, in URDF order.
  std::vector<int> dof_of_joint(urdf.joints.size(), -1);
  for (size_t j = 0; j < urdf.joints.size(); ++j) {
    const UrdfJoint& J = urdf.joints[j];
    if (J.type == UrdfJoint::Fixed || !J.mimic_joint.empty()) continue;
    // Joints of the subtree only: the child is below base_link, and not base_link itself
    // (the joint above base_link is replaced by the free base pose).
    if (new_index[size_t(index.link.at(J.child))] <= 0) continue;
    dof_of_joint[j] = h.num_dofs();
    h.dof_names.push_back(J.name);
    h.dof_lower.push_back(J.lower);
    h.dof_upper.push_back(J.upper);
  }
  for (size_t k = 0; k < order.size(); ++k) {
    h.link_names.push_back(urdf.links[size_t(order[k])].name);
    h.link_parent.push_back(k == 0 ? -1 : new_index[size_t(index.link.at(urdf.joints[size_t(joint_of_link[k])].parent))]);
    if (k == 0) continue;
    const UrdfJoint& J = urdf.joints[size_t(joint_of_link[k])];
    HandJoint hj;
    hj.name = J.name;
    hj.type = J.type;
    hj.origin = J.origin;
    hj.axis = J.axis;
    hj.lower = J.lower;
    hj.upper = J.upper;
    if (J.type != UrdfJoint::Fixed) {
      const MimicDriver m = resolve_mimic(urdf, index, joint_of_link[k]);
      hj.is_mimic = !J.mimic_joint.empty();
      hj.multiplier = m.multiplier;
      hj.offset = m.offset;
      hj.dof = dof_of_joint[size_t(m.driver)];
      if (hj.dof < 0)
        fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' mimics joint '", urdf.joints[size_t(m.driver)].name,
             "', which is outside the hand below base_link");
    }
    h.joints.push_back(hj);
  }
  return order;
}

}  // namespace graspd
