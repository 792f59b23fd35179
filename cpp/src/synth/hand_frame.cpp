#include "synth/hand_frame.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "common/error.hpp"
#include "kinematics/fk.hpp"
#include "synth/hand_infer.hpp"

namespace graspd {
namespace {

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
  const HandInference m = infer_hand(h);
  HandFrame f;
  f.palm_link = m.palm_link;
  f.center = m.center;
  f.normal = m.normal;
  f.finger = m.finger;
  f.open_q = m.open_q;
  return f;
}

double auto_approach_distance(const HandModel& h, const HandFrame& f) {
  double out = 0, size = 0;
  for (const Vec3& p : points_about(h, f.palm_link, f.center, f.open_q)) {
    out = std::max(out, p.dot(f.normal));
    size = std::max(size, p.norm());
  }
  return out + kApproachClearance * size;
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
