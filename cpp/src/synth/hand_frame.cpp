#include "synth/hand_frame.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "common/error.hpp"
#include "kinematics/fk.hpp"

namespace graspd {
namespace {

// Mean contact point of each link in the base frame at configuration q (links without points: NaN-free zero, count 0).
void link_centres(const HandModel& h, const std::vector<double>& q, std::vector<Vec3>& c) {
  std::vector<Pose> poses(h.num_links());
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  fk_link_poses(h, base, q.data(), poses.data());
  c.assign(h.num_links(), Vec3::Zero());
  for (int l = 0; l < h.num_links(); ++l) {
    const int b = h.link_point_begin[l], e = h.link_point_begin[l + 1];
    for (int i = b; i < e; ++i) c[l] += poses[l].apply(h.point_local[i]);
    if (e > b) c[l] /= double(e - b);
  }
}

Vec3 parse_vec3(const tinyxml2::XMLElement* e, const char* attr, const std::string& source) {
  std::istringstream is(e->Attribute(attr));
  Vec3 v;
  if (!(is >> v.x() >> v.y() >> v.z()) || !v.allFinite())
    fail(GRASPD_ERR_PARSE, source, ":", e->GetLineNum(), ": attribute ", attr, " must be three numbers");
  std::string rest;
  if (is >> rest) fail(GRASPD_ERR_PARSE, source, ":", e->GetLineNum(), ": attribute ", attr, " has extra text");
  return v;
}

}  // namespace

HandFrame default_hand_frame(const HandModel& h) {
  const int nl = h.num_links(), nd = h.num_dofs();
  HandFrame f;
  f.open_q.resize(nd);
  for (int j = 0; j < nd; ++j) f.open_q[j] = std::clamp(0.0, h.dof_lower[j], h.dof_upper[j]);
  // Leaves: links with points and no descendant with points ("fingertips").
  std::vector<int> has_pts_below(nl, 0);
  for (int l = nl - 1; l >= 0; --l) {
    if (h.link_point_begin[l + 1] > h.link_point_begin[l]) has_pts_below[l] += 1;
    if (l > 0 && has_pts_below[l]) has_pts_below[h.link_parent[l]] += 1;
  }
  std::vector<int> tips;
  for (int l = 0; l < nl; ++l) {
    if (h.link_point_begin[l + 1] == h.link_point_begin[l]) continue;
    bool leaf = true;
    for (int k = l + 1; k < nl; ++k)
      if (h.link_parent[k] == l && has_pts_below[k]) leaf = false;
    if (leaf) tips.push_back(l);
  }
  // Palm: deepest common ancestor of the tips (the root when the tips have no common child).
  auto ancestors = [&](int l) {
    std::vector<int> a;
    for (; l >= 0; l = h.link_parent[l]) a.push_back(l);
    std::reverse(a.begin(), a.end());
    return a;
  };
  if (!tips.empty()) {
    std::vector<int> common = ancestors(tips[0]);
    for (int t : tips) {
      const std::vector<int> a = ancestors(t);
      size_t k = 0;
      while (k < common.size() && k < a.size() && common[k] == a[k]) ++k;
      common.resize(k);
    }
    f.palm_link = common.empty() ? 0 : common.back();
    if (std::find(tips.begin(), tips.end(), f.palm_link) != tips.end() && tips.size() > 1)
      f.palm_link = h.link_parent[f.palm_link] >= 0 ? h.link_parent[f.palm_link] : 0;
  }
  std::vector<Vec3> c_open, c_move;
  link_centres(h, f.open_q, c_open);
  std::vector<Pose> poses(nl);
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  fk_link_poses(h, base, f.open_q.data(), poses.data());
  const Pose& Tp = poses[f.palm_link];
  // Palm geometry centre (its points, or its link origin).
  const int pb = h.link_point_begin[f.palm_link], pe = h.link_point_begin[f.palm_link + 1];
  Vec3 centre = Vec3::Zero();
  for (int i = pb; i < pe; ++i) centre += h.point_local[i];
  if (pe > pb) centre /= double(pe - pb);
  // Finger direction and closing motion, in the palm frame.
  Vec3 tip_mean = Vec3::Zero();
  for (int t : tips) tip_mean += Tp.inverse().apply(c_open[t]);
  Vec3 fd = tips.empty() ? Vec3::UnitZ() : Vec3(tip_mean / double(tips.size()) - centre);
  if (!(fd.norm() > 1e-9)) fd = Vec3::UnitZ();
  fd.normalize();
  Vec3 close = Vec3::Zero();
  double moved = 0;
  for (int j = 0; j < nd; ++j) {
    std::vector<double> q = f.open_q;
    const double lo = h.dof_lower[j], up = h.dof_upper[j];
    if (!std::isfinite(lo) || !std::isfinite(up)) continue;  // unbounded (continuous): no closing direction
    const double target = (up - q[j] >= q[j] - lo) ? up : lo;
    q[j] += 0.1 * (target - q[j]);
    link_centres(h, q, c_move);
    for (int t : tips) {
      close += Tp.R.transpose() * (c_move[t] - c_open[t]);
      moved += (c_move[t] - c_open[t]).norm();
    }
  }
  Vec3 n = close - close.dot(fd) * fd;
  if (n.norm() > 0.3 * moved && n.norm() > 1e-12) {
    // A hand: the fingers close over the palm.
    f.normal = n.normalized();
    f.finger = fd;
  } else {
    // A gripper: the fingers close toward each other; it approaches along them.
    f.normal = fd;
    Vec3 across = tips.size() >= 2 ? Vec3(Tp.inverse().apply(c_open[tips[0]]) - Tp.inverse().apply(c_open[tips[1]]))
                                   : fd.unitOrthogonal();
    across -= across.dot(fd) * fd;
    f.finger = across.norm() > 1e-9 ? Vec3(across.normalized()) : Vec3(fd.unitOrthogonal());
  }
  // Move the centre onto the palm's face along the normal.
  double off = 0;
  for (int i = pb; i < pe; ++i) off = std::max(off, (h.point_local[i] - centre).dot(f.normal));
  f.center = centre + off * f.normal;
  return f;
}

void apply_hand_spec(const HandModel& h, const std::string& xml, const std::string& source, HandFrame& f) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    fail(GRASPD_ERR_PARSE, source, ":", doc.ErrorLineNum(), ": ", doc.ErrorStr());
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "graspd_hand_spec")
    fail(GRASPD_ERR_PARSE, source, ": the root element must be <graspd_hand_spec>");
  bool normal_set = false, finger_set = false;
  if (const tinyxml2::XMLElement* palm = root->FirstChildElement("palm")) {
    if (const char* link = palm->Attribute("link")) {
      auto it = std::find(h.link_names.begin(), h.link_names.end(), link);
      if (it == h.link_names.end())
        fail(GRASPD_ERR_PARSE, source, ":", palm->GetLineNum(), ": palm link '", link, "' is not in the hand");
      f.palm_link = int(it - h.link_names.begin());
    }
    if (palm->Attribute("center")) f.center = parse_vec3(palm, "center", source);
    if (palm->Attribute("normal")) {
      f.normal = parse_vec3(palm, "normal", source);
      normal_set = true;
    }
    if (palm->Attribute("finger")) {
      f.finger = parse_vec3(palm, "finger", source);
      finger_set = true;
    }
    if (!(f.normal.norm() > 1e-9) || !(f.finger.norm() > 1e-9))
      fail(GRASPD_ERR_PARSE, source, ":", palm->GetLineNum(), ": palm normal and finger must be nonzero");
    f.normal.normalize();
    // Keep finger orthogonal to normal: the one the file gives wins.
    if (normal_set && !finger_set) f.finger = f.finger - f.finger.dot(f.normal) * f.normal;
    else if (finger_set && !normal_set) f.normal = f.normal - f.normal.dot(f.finger.normalized()) * f.finger.normalized();
    else f.finger = f.finger - f.finger.dot(f.normal) * f.normal;
    if (!(f.finger.norm() > 1e-9) || !(f.normal.norm() > 1e-9))
      fail(GRASPD_ERR_PARSE, source, ":", palm->GetLineNum(), ": palm normal and finger are parallel");
    f.finger.normalize();
    f.normal.normalize();
  }
  if (const tinyxml2::XMLElement* open = root->FirstChildElement("open_pose")) {
    for (const tinyxml2::XMLElement* j = open->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char* name = j->Attribute("name");
      double value = 0;
      if (!name || j->QueryDoubleAttribute("value", &value) != tinyxml2::XML_SUCCESS || !std::isfinite(value))
        fail(GRASPD_ERR_PARSE, source, ":", j->GetLineNum(), ": <joint> needs name and a numeric value");
      auto it = std::find(h.dof_names.begin(), h.dof_names.end(), name);
      if (it == h.dof_names.end())
        fail(GRASPD_ERR_PARSE, source, ":", j->GetLineNum(), ": joint '", name, "' is not a degree of freedom of the hand");
      const int d = int(it - h.dof_names.begin());
      if (value < h.dof_lower[d] || value > h.dof_upper[d])
        fail(GRASPD_ERR_PARSE, source, ":", j->GetLineNum(), ": joint '", name, "' value ", value,
             " is outside its limits [", h.dof_lower[d], ", ", h.dof_upper[d], "]");
      f.open_q[d] = value;
    }
  }
}

}  // namespace graspd
