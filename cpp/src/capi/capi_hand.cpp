// C ABI of hands: options, creation from URDF, and the model's structure (links, dofs,
// joints, contact points, link geometry, self-collision pairs).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "capi/capi_internal.hpp"
#include "kinematics/resolve_uri.hpp"
#include "kinematics/urdf.hpp"

using namespace graspd::capi;
using graspd::fail;

namespace {

// "a,b;c,d" -> {(a, b), (c, d)}: pairs separated by ';' or '\n', names by ','; spaces trimmed.
std::vector<graspd::LinkPair> parse_link_pairs(const char* s, const char* what) {
  std::vector<graspd::LinkPair> out;
  if (!s) return out;
  auto trim = [](std::string t) {
    const size_t b = t.find_first_not_of(" \t\r"), e = t.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
  };
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, ';')) {
    std::istringstream lines(item);
    std::string pair;
    while (std::getline(lines, pair, '\n')) {
      if (trim(pair).empty()) continue;
      const size_t comma = pair.find(',');
      if (comma == std::string::npos || pair.find(',', comma + 1) != std::string::npos)
        fail(GRASPD_ERR_INVALID_ARGUMENT, what, ": expected two link names 'a,b', got '", trim(pair), "'");
      const std::string a = trim(pair.substr(0, comma)), b = trim(pair.substr(comma + 1));
      if (a.empty() || b.empty()) fail(GRASPD_ERR_INVALID_ARGUMENT, what, ": empty link name in '", trim(pair), "'");
      out.emplace_back(a, b);
    }
  }
  return out;
}

graspd::HandOptions to_options(const graspd_hand_options* o) {
  graspd::HandOptions out;
  if (!o) return out;
  if (o->base_link) out.base_link = o->base_link;
  if (o->geometry != GRASPD_GEOMETRY_COLLISION && o->geometry != GRASPD_GEOMETRY_VISUAL)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "geometry must be GRASPD_GEOMETRY_COLLISION (0) or GRASPD_GEOMETRY_VISUAL (1)");
  out.visual = o->geometry == GRASPD_GEOMETRY_VISUAL;
  if (o->n_points < 0 || o->n_points > 1000000)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "n_points must be in [0, 1000000], got ", o->n_points);
  out.n_points = o->n_points;
  out.seed = o->seed;
  if (o->package_dirs) out.package_dirs = graspd::split_package_dirs(o->package_dirs);
  if (o->link_sdf_resolution < 0 || o->link_sdf_resolution == 1 || o->link_sdf_resolution > 256)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "link_sdf_resolution must be 0 (default) or in [2, 256], got ",
         o->link_sdf_resolution);
  if (o->link_sdf_resolution > 0) out.link_sdf_resolution = o->link_sdf_resolution;
  out.extra_collision_pairs = parse_link_pairs(o->extra_collision_pairs, "extra_collision_pairs");
  out.remove_collision_pairs = parse_link_pairs(o->remove_collision_pairs, "remove_collision_pairs");
  out.self_collision_margin = o->self_collision_margin;
  return out;
}

// Reads the URDF (from a file when `path` is given, else the text `xml`) and builds the
// hand; every allocation happens inside guard().
graspd_status create_hand(const char* path, const char* xml, const char* base_dir, const graspd_hand_options* opts,
                          graspd_hand** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    std::string text, dir, source;
    if (path) {
      std::ifstream f(path, std::ios::binary);
      if (!f) fail(GRASPD_ERR_IO, "cannot open URDF file '", path, "'");
      std::ostringstream ss;
      ss << f.rdbuf();
      text = ss.str();
      dir = std::filesystem::absolute(std::filesystem::path(path)).parent_path().string();
      source = path;
    } else {
      need(xml, "urdf_xml");
      text = xml;
      dir = base_dir ? base_dir : "";
      source = "<urdf string>";
    }
    const graspd::HandOptions o = to_options(opts);
    const graspd::UrdfModel urdf = graspd::parse_urdf(text, source);
    auto h = std::make_unique<graspd_hand>();
    h->model = graspd::build_hand(urdf, dir, o);
    *out = h.release();
  });
}

}  // namespace

extern "C" {

void graspd_hand_options_default(graspd_hand_options* o) {
  if (!o) return;
  o->base_link = nullptr;
  o->geometry = GRASPD_GEOMETRY_COLLISION;
  o->n_points = 3000;
  o->seed = 0;
  o->package_dirs = nullptr;
  o->link_sdf_resolution = 0;
  o->extra_collision_pairs = nullptr;
  o->remove_collision_pairs = nullptr;
  o->self_collision_margin = 2e-3;
}

graspd_status graspd_hand_create_from_urdf(const char* urdf_path, const graspd_hand_options* opts,
                                           graspd_hand** out) {
  if (!urdf_path) {
    return guard([&] {
      if (out) *out = nullptr;
      fail(GRASPD_ERR_INVALID_ARGUMENT, "urdf_path must not be NULL");
    });
  }
  return create_hand(urdf_path, nullptr, nullptr, opts, out);
}

graspd_status graspd_hand_create_from_urdf_string(const char* urdf_xml, const char* base_dir,
                                                  const graspd_hand_options* opts, graspd_hand** out) {
  if (!urdf_xml) {
    return guard([&] {
      if (out) *out = nullptr;
      fail(GRASPD_ERR_INVALID_ARGUMENT, "urdf_xml must not be NULL");
    });
  }
  return create_hand(nullptr, urdf_xml, base_dir, opts, out);
}

void graspd_hand_destroy(graspd_hand* hand) { delete hand; }

graspd_status graspd_hand_get_sizes(const graspd_hand* hand, int64_t* num_links, int64_t* num_dofs,
                                    int64_t* num_joints, int64_t* num_points) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    if (num_links) *num_links = h.num_links();
    if (num_dofs) *num_dofs = h.num_dofs();
    if (num_joints) *num_joints = int64_t(h.joints.size());
    if (num_points) *num_points = h.num_points();
  });
}

const char* graspd_hand_name(const graspd_hand* hand) { return hand ? hand->model->name.c_str() : nullptr; }

const char* graspd_hand_link_name(const graspd_hand* hand, int64_t i) {
  if (!hand || i < 0 || i >= hand->model->num_links()) return nullptr;
  return hand->model->link_names[i].c_str();
}

graspd_status graspd_hand_link_parent(const graspd_hand* hand, int64_t i, int64_t* out) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(out, "out");
    if (i < 0 || i >= h.num_links()) fail(GRASPD_ERR_INVALID_ARGUMENT, "link index ", i, " out of range");
    *out = h.link_parent[i];
  });
}

const char* graspd_hand_dof_name(const graspd_hand* hand, int64_t j) {
  if (!hand || j < 0 || j >= hand->model->num_dofs()) return nullptr;
  return hand->model->dof_names[j].c_str();
}

graspd_status graspd_hand_dof_limits(const graspd_hand* hand, double* lower, int64_t lower_capacity, double* upper,
                                     int64_t upper_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need_capacity(lower, lower_capacity, h.num_dofs(), "lower", "num_dofs");
    need_capacity(upper, upper_capacity, h.num_dofs(), "upper", "num_dofs");
    for (int j = 0; j < h.num_dofs(); ++j) {
      if (lower) lower[j] = h.dof_lower[j];
      if (upper) upper[j] = h.dof_upper[j];
    }
  });
}

graspd_status graspd_hand_neutral(const graspd_hand* hand, double* q, int64_t q_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    if (h.num_dofs() == 0) return;
    need(q, "q");
    need_capacity(q, q_capacity, h.num_dofs(), "q", "num_dofs");
    for (int j = 0; j < h.num_dofs(); ++j) q[j] = h.dof_mid(j);
  });
}

graspd_status graspd_hand_joint_info(const graspd_hand* hand, int64_t i, graspd_joint_info* out) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(out, "out");
    if (i < 0 || i >= int64_t(h.joints.size())) fail(GRASPD_ERR_INVALID_ARGUMENT, "joint index ", i, " out of range");
    const graspd::HandJoint& j = h.joints[i];
    graspd_joint_info info{};
    info.name = j.name.c_str();
    switch (j.type) {
      case graspd::UrdfJoint::Fixed: info.type = GRASPD_JOINT_FIXED; break;
      case graspd::UrdfJoint::Revolute: info.type = GRASPD_JOINT_REVOLUTE; break;
      case graspd::UrdfJoint::Continuous: info.type = GRASPD_JOINT_CONTINUOUS; break;
      case graspd::UrdfJoint::Prismatic: info.type = GRASPD_JOINT_PRISMATIC; break;
    }
    info.child_link = i + 1;
    info.parent_link = h.link_parent[i + 1];
    info.dof = j.dof;
    info.multiplier = j.multiplier;
    info.offset = j.offset;
    info.is_mimic = j.is_mimic ? 1 : 0;
    for (int k = 0; k < 3; ++k) info.axis[k] = j.axis[k];
    info.lower = j.lower;
    info.upper = j.upper;
    *out = info;
  });
}


graspd_status graspd_hand_contact_points(const graspd_hand* hand, double* points, int64_t points_capacity,
                                         double* normals, int64_t normals_capacity, int32_t* links,
                                         int64_t links_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    const int64_t np = h.num_points();
    need_capacity(points, points_capacity, 3 * np, "points", "num_points x 3");
    need_capacity(normals, normals_capacity, 3 * np, "normals", "num_points x 3");
    need_capacity(links, links_capacity, np, "links", "num_points");
    for (int i = 0; i < h.num_points(); ++i)
      for (int k = 0; k < 3; ++k) {
        if (points) points[3 * i + k] = h.point_local[i][k];
        if (normals) normals[3 * i + k] = h.point_normal[i][k];
        if (links && k == 0) links[i] = h.point_link[i];
      }
  });
}

graspd_status graspd_hand_link_mesh(const graspd_hand* hand, int64_t link, double* vertices, int64_t* nv,
                                    int32_t* faces, int64_t* nf) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(nv, "nv");
    need(nf, "nf");
    if (link < 0 || link >= h.num_links()) fail(GRASPD_ERR_INVALID_ARGUMENT, "link index ", link, " out of range");
    export_mesh(h.link_mesh[link], vertices, nv, faces, nf);
  });
}

graspd_status graspd_hand_link_shapes(const graspd_hand* hand, int64_t link, graspd_link_shape* shapes, int64_t* n) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(n, "n");
    if (link < 0 || link >= h.num_links()) fail(GRASPD_ERR_INVALID_ARGUMENT, "link index ", link, " out of range");
    const auto& S = h.link_shapes[size_t(link)];
    if (shapes) {
      if (*n < int64_t(S.size()))
        fail(GRASPD_ERR_INVALID_ARGUMENT, "shapes holds ", *n, " entries, link ", link, " has ", S.size());
      for (size_t k = 0; k < S.size(); ++k) {
        const graspd::UrdfGeometry& g = S[k].geometry;
        graspd_link_shape& o = shapes[k];
        o = graspd_link_shape{};
        switch (g.type) {
          case graspd::UrdfGeometry::Box: o.type = GRASPD_SHAPE_BOX; break;
          case graspd::UrdfGeometry::Cylinder: o.type = GRASPD_SHAPE_CYLINDER; break;
          case graspd::UrdfGeometry::Sphere: o.type = GRASPD_SHAPE_SPHERE; break;
          case graspd::UrdfGeometry::Mesh: o.type = GRASPD_SHAPE_MESH; break;
        }
        for (int c = 0; c < 3; ++c) o.size[c] = g.size[c], o.scale[c] = g.scale[c];
        o.radius = g.radius;
        o.length = g.length;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) o.pose[4 * r + c] = g.origin.R(r, c);
          o.pose[4 * r + 3] = g.origin.p[r];
        }
        o.pose[15] = 1;
        o.face_begin = S[k].face_begin, o.face_end = S[k].face_end;
        o.vertex_begin = S[k].vertex_begin, o.vertex_end = S[k].vertex_end;
      }
    }
    *n = int64_t(S.size());
  });
}


namespace {
graspd_status copy_pairs(const graspd_hand* hand, bool unordered, int64_t* npairs, int32_t* pairs,
                         int64_t pairs_capacity) {
  return guard([&] {
    const graspd::HandModel& h = model_of(hand);
    need(npairs, "npairs");
    const auto& P = unordered ? h.link_pairs : h.collision_pairs;
    const int64_t n = int64_t(P.size());
    need_capacity(pairs, pairs_capacity, 2 * n, "pairs", "npairs x 2");
    *npairs = n;
    if (pairs)
      for (size_t i = 0; i < P.size(); ++i) {
        pairs[2 * i] = P[i].first;
        pairs[2 * i + 1] = P[i].second;
      }
  });
}
}  // namespace

graspd_status graspd_hand_collision_pairs(const graspd_hand* hand, int64_t* npairs, int32_t* pairs,
                                          int64_t pairs_capacity) {
  return copy_pairs(hand, false, npairs, pairs, pairs_capacity);
}

graspd_status graspd_hand_self_collision_link_pairs(const graspd_hand* hand, int64_t* npairs, int32_t* pairs,
                                                    int64_t pairs_capacity) {
  return copy_pairs(hand, true, npairs, pairs, pairs_capacity);
}

}  // extern "C"
