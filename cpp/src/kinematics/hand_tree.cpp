#include "kinematics/hand_tree.hpp"

#include <algorithm>
#include <string>
#include <vector>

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

// The existing joint a misspelt name most likely meant, or "" when none is close: a name that
// ends with it or that it ends with (a prefix slip of xacro: 'index_q1' for 'Right_index_q1'),
// the one sharing the longest prefix with `referrer` (the joint that names it: 'Right_index_q2'
// means 'Right_index_q1', not 'Left_index_q1'), then the shortest added or dropped prefix; else
// the nearest by edit distance within a third of its length; ties go to URDF order.
std::string closest_joint(const UrdfModel& urdf, const std::string& name, const std::string& referrer) {
  auto ends_with = [](const std::string& s, const std::string& t) {
    return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
  };
  auto shared_prefix = [](const std::string& a, const std::string& b) {
    size_t k = 0;
    while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
    return k;
  };
  std::string best;
  size_t best_shared = 0, best_extra = std::string::npos;
  for (const UrdfJoint& J : urdf.joints) {
    if (J.name.empty() || name.empty() || J.name == referrer) continue;
    if (ends_with(J.name, name) || ends_with(name, J.name)) {
      const size_t extra = J.name.size() > name.size() ? J.name.size() - name.size() : name.size() - J.name.size();
      const size_t shared = shared_prefix(J.name, referrer);
      if (best.empty() || shared > best_shared || (shared == best_shared && extra < best_extra))
        best = J.name, best_shared = shared, best_extra = extra;
    }
  }
  if (!best.empty()) return best;
  const size_t limit = name.size() / 3;
  size_t best_d = limit + 1;
  for (const UrdfJoint& J : urdf.joints) {
    // Levenshtein distance, one row at a time.
    std::vector<size_t> row(J.name.size() + 1);
    for (size_t k = 0; k <= J.name.size(); ++k) row[k] = k;
    for (size_t i = 1; i <= name.size(); ++i) {
      size_t diag = row[0];
      row[0] = i;
      for (size_t k = 1; k <= J.name.size(); ++k) {
        const size_t up = row[k];
        row[k] = std::min({row[k] + 1, row[k - 1] + 1, diag + (name[i - 1] == J.name[k - 1] ? 0 : 1)});
        diag = up;
      }
    }
    if (row.back() < best_d) best = J.name, best_d = row.back();
  }
  return best;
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
    if (it == index.joint.end()) {
      const std::string guess = closest_joint(urdf, C.mimic_joint, C.name);
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", C.name, "' mimics joint '", C.mimic_joint, "', which does not exist",
           guess.empty() ? std::string() : " (did you mean '" + guess + "'?)");
    }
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
