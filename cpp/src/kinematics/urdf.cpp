#include "kinematics/urdf.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "common/error.hpp"

namespace graspd {
namespace {

using tinyxml2::XMLElement;

struct Ctx {
  const std::string& source;
  [[noreturn]] void error(const XMLElement* e, const std::string& msg) const {
    fail(GRASPD_ERR_PARSE, source, ":", e ? e->GetLineNum() : 0, ": ", msg);
  }
};

std::vector<double> parse_numbers(const Ctx& c, const XMLElement* e, const char* attr, size_t n,
                                  const char* fallback) {
  const char* s = e->Attribute(attr);
  if (!s) {
    if (!fallback) c.error(e, std::string("<") + e->Name() + "> needs attribute '" + attr + "'");
    s = fallback;
  }
  std::vector<double> out;
  const char* p = s;
  while (*p) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) c.error(e, std::string("attribute '") + attr + "' is not a list of numbers: '" + s + "'");
    if (!std::isfinite(v)) c.error(e, std::string("attribute '") + attr + "' is not finite: '" + s + "'");
    out.push_back(v);
    p = end;
  }
  if (out.size() != n) {
    std::ostringstream os;
    os << "attribute '" << attr << "' needs " << n << " numbers, got '" << s << "'";
    c.error(e, os.str());
  }
  return out;
}

Pose parse_origin(const Ctx& c, const XMLElement* parent) {
  const XMLElement* o = parent->FirstChildElement("origin");
  if (!o) return Pose{};
  const auto xyz = parse_numbers(c, o, "xyz", 3, "0 0 0");
  const auto rpy = parse_numbers(c, o, "rpy", 3, "0 0 0");
  return Pose{rpy_to_matrix(rpy[0], rpy[1], rpy[2]), Vec3(xyz[0], xyz[1], xyz[2])};
}

double parse_double(const Ctx& c, const XMLElement* e, const char* attr, double fallback, bool required) {
  const char* s = e->Attribute(attr);
  if (!s) {
    if (required) c.error(e, std::string("<") + e->Name() + "> needs attribute '" + attr + "'");
    return fallback;
  }
  return parse_numbers(c, e, attr, 1, nullptr)[0];
}

void parse_geometry(const Ctx& c, const XMLElement* holder, std::vector<UrdfGeometry>& out) {
  const XMLElement* g = holder->FirstChildElement("geometry");
  if (!g) c.error(holder, std::string("<") + holder->Name() + "> has no <geometry>");
  const XMLElement* shape = g->FirstChildElement();
  if (!shape) c.error(g, "<geometry> is empty");
  UrdfGeometry geo;
  geo.origin = parse_origin(c, holder);
  const std::string kind = shape->Name();
  if (kind == "box") {
    geo.type = UrdfGeometry::Box;
    const auto s = parse_numbers(c, shape, "size", 3, nullptr);
    geo.size = Vec3(s[0], s[1], s[2]);
  } else if (kind == "cylinder") {
    geo.type = UrdfGeometry::Cylinder;
    geo.radius = parse_double(c, shape, "radius", 0, true);
    geo.length = parse_double(c, shape, "length", 0, true);
  } else if (kind == "sphere") {
    geo.type = UrdfGeometry::Sphere;
    geo.radius = parse_double(c, shape, "radius", 0, true);
  } else if (kind == "mesh") {
    geo.type = UrdfGeometry::Mesh;
    const char* fn = shape->Attribute("filename");
    if (!fn || !*fn) c.error(shape, "<mesh> needs attribute 'filename'");
    geo.filename = fn;
    if (shape->Attribute("scale")) {
      const auto s = parse_numbers(c, shape, "scale", 3, nullptr);
      geo.scale = Vec3(s[0], s[1], s[2]);
    }
  } else {
    c.error(shape, "unsupported geometry <" + kind + ">");
  }
  out.push_back(geo);
}

}  // namespace

UrdfModel parse_urdf(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    std::ostringstream os;
    os << source << ":" << doc.ErrorLineNum() << ": malformed XML: " << doc.ErrorStr();
    throw Error(GRASPD_ERR_PARSE, os.str());
  }
  Ctx c{source};
  const XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) c.error(doc.RootElement(), "no <robot> element: not a URDF file");
  UrdfModel m;
  m.name = robot->Attribute("name") ? robot->Attribute("name") : "";
  for (const XMLElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    UrdfLink l;
    const char* name = e->Attribute("name");
    if (!name || !*name) c.error(e, "<link> needs attribute 'name'");
    l.name = name;
    for (const XMLElement* v = e->FirstChildElement("visual"); v; v = v->NextSiblingElement("visual"))
      parse_geometry(c, v, l.visual);
    for (const XMLElement* v = e->FirstChildElement("collision"); v; v = v->NextSiblingElement("collision"))
      parse_geometry(c, v, l.collision);
    m.links.push_back(std::move(l));
  }
  for (const XMLElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    UrdfJoint j;
    j.line = e->GetLineNum();
    const char* name = e->Attribute("name");
    if (!name || !*name) c.error(e, "<joint> needs attribute 'name'");
    j.name = name;
    const char* type = e->Attribute("type");
    if (!type) c.error(e, "joint '" + j.name + "' needs attribute 'type'");
    const std::string t = type;
    if (t == "fixed") j.type = UrdfJoint::Fixed;
    else if (t == "revolute") j.type = UrdfJoint::Revolute;
    else if (t == "continuous") j.type = UrdfJoint::Continuous;
    else if (t == "prismatic") j.type = UrdfJoint::Prismatic;
    else c.error(e, "joint '" + j.name + "' has type '" + t + "'; graspd supports fixed, revolute, continuous and prismatic joints");
    const XMLElement* p = e->FirstChildElement("parent");
    const XMLElement* ch = e->FirstChildElement("child");
    if (!p || !p->Attribute("link")) c.error(e, "joint '" + j.name + "' needs <parent link=...>");
    if (!ch || !ch->Attribute("link")) c.error(e, "joint '" + j.name + "' needs <child link=...>");
    j.parent = p->Attribute("link");
    j.child = ch->Attribute("link");
    j.origin = parse_origin(c, e);
    if (const XMLElement* a = e->FirstChildElement("axis")) {
      const auto v = parse_numbers(c, a, "xyz", 3, "1 0 0");
      const Vec3 ax(v[0], v[1], v[2]);
      if (j.type != UrdfJoint::Fixed && !(ax.norm() > 1e-12))
        c.error(a, "joint '" + j.name + "' has a zero axis");
      j.axis = ax.norm() > 1e-12 ? Vec3(ax.normalized()) : Vec3::UnitX();
    }
    if (const XMLElement* l = e->FirstChildElement("limit")) {
      j.lower = parse_double(c, l, "lower", 0, false);
      j.upper = parse_double(c, l, "upper", 0, false);
    } else if (j.type == UrdfJoint::Revolute || j.type == UrdfJoint::Prismatic) {
      c.error(e, "joint '" + j.name + "' (" + t + ") needs a <limit>");
    }
    if (j.type == UrdfJoint::Continuous) {
      j.lower = -INFINITY;
      j.upper = INFINITY;
    }
    if (j.lower > j.upper) c.error(e, "joint '" + j.name + "' has lower limit above upper limit");
    if (const XMLElement* mm = e->FirstChildElement("mimic")) {
      const char* mj = mm->Attribute("joint");
      if (!mj || !*mj) c.error(mm, "<mimic> needs attribute 'joint'");
      j.mimic_joint = mj;
      j.mimic_multiplier = parse_double(c, mm, "multiplier", 1.0, false);
      j.mimic_offset = parse_double(c, mm, "offset", 0.0, false);
    }
    m.joints.push_back(std::move(j));
  }
  if (m.links.empty()) c.error(robot, "URDF has no <link>");
  return m;
}

}  // namespace graspd
