// URDF parsing (tinyxml2) into a plain description; no geometry is loaded here.
#pragma once
#include <string>
#include <vector>

#include "common/math.hpp"

namespace graspd {

struct UrdfGeometry {
  enum Type { Box, Cylinder, Sphere, Mesh } type = Box;
  Vec3 size = Vec3::Zero();   // box edge lengths [m]
  double radius = 0, length = 0;
  std::string filename;       // mesh URI as written in the URDF
  Vec3 scale = Vec3::Ones();
  Pose origin;                // geometry frame in the link frame
};

struct UrdfLink {
  std::string name;
  std::vector<UrdfGeometry> visual, collision;
};

struct UrdfJoint {
  std::string name;
  enum Type { Fixed, Revolute, Continuous, Prismatic } type = Fixed;
  std::string parent, child;
  Pose origin;                // joint frame in the parent link frame
  Vec3 axis = Vec3::UnitX();  // unit, in the joint frame
  double lower = 0, upper = 0;
  std::string mimic_joint;    // empty if not a mimic joint
  double mimic_multiplier = 1, mimic_offset = 0;
  int line = 0;               // line in the URDF file, for messages
};

struct UrdfModel {
  std::string name;
  std::vector<UrdfLink> links;
  std::vector<UrdfJoint> joints;  // in file order
};

// Parses URDF text; `source` names it in error messages. Throws graspd::Error with
// GRASPD_ERR_PARSE for malformed XML or attributes.
UrdfModel parse_urdf(const std::string& xml, const std::string& source);

}  // namespace graspd
