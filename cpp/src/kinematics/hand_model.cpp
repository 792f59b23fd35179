#include "kinematics/hand_model.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "common/error.hpp"
#include "common/rng.hpp"
#include "kinematics/fk.hpp"

namespace graspd {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_paths(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == ':' || ch == ';') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

TriMesh geometry_mesh(const UrdfGeometry& g, const std::string& urdf_dir,
                      const std::vector<std::string>& package_dirs, const std::string& link) {
  TriMesh m;
  switch (g.type) {
    case UrdfGeometry::Box: m = make_box(g.size); break;
    case UrdfGeometry::Cylinder: m = make_cylinder(g.radius, g.length); break;
    case UrdfGeometry::Sphere: m = make_sphere(g.radius); break;
    case UrdfGeometry::Mesh: {
      const std::string path = resolve_uri(g.filename, urdf_dir, package_dirs);
      try {
        m = load_mesh(path, g.scale);
      } catch (const Error& e) {
        fail(e.status(), "link '", link, "': ", e.what());
      }
      break;
    }
  }
  m.transform(g.origin);
  return m;
}

// Area-weighted stratified candidates, then farthest-point selection in the
// rest-pose frame of the hand so the points spread evenly over all links.
void sample_points(HandModel& h, int64_t n, uint64_t seed) {
  h.point_local.clear();
  h.point_normal.clear();
  h.point_link.clear();
  h.point_local_soa.clear();
  struct Tri { int link; Vec3 a, b, c; double area; };
  std::vector<Tri> tris;
  double total = 0;
  for (int l = 0; l < h.num_links(); ++l)
    for (const auto& f : h.link_mesh[l].faces) {
      const auto& V = h.link_mesh[l].vertices;
      const double a = 0.5 * (V[f[1]] - V[f[0]]).cross(V[f[2]] - V[f[0]]).norm();
      if (!(a > 0)) continue;
      tris.push_back({l, V[f[0]], V[f[1]], V[f[2]], a});
      total += a;
    }
  h.link_point_begin.assign(h.num_links() + 1, 0);
  if (n == 0) return;
  if (tris.empty() || !(total > 0))
    fail(GRASPD_ERR_INVALID_MESH, "hand '", h.name, "' has no link geometry to place contact points on");
  std::vector<double> cdf(tris.size());
  double acc = 0;
  for (size_t i = 0; i < tris.size(); ++i) cdf[i] = (acc += tris[i].area / total);
  Rng rng(seed);
  // Farthest-point selection costs n x m distance evaluations: up to 20,000 points it
  // picks from 8 n candidates; beyond that the stratified samples are kept as they are.
  constexpr int64_t kMaxSelected = 20000;
  const int64_t m = n <= kMaxSelected ? 8 * n : n;
  std::vector<Vec3> cand_local(m), cand_normal(m);
  std::vector<int> cand_link(m);
  for (int64_t i = 0; i < m; ++i) {
    const double u = (double(i) + rng.uniform()) / double(m);
    size_t t = std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin();
    if (t >= tris.size()) t = tris.size() - 1;
    double r1 = rng.uniform(), r2 = rng.uniform();
    if (r1 + r2 > 1) {
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    const Tri& T = tris[t];
    cand_local[i] = T.a + r1 * (T.b - T.a) + r2 * (T.c - T.a);
    cand_normal[i] = (T.b - T.a).cross(T.c - T.a).normalized();
    cand_link[i] = T.link;
  }
  // Rest pose: joints at the middle of their range (0 for unbounded ones).
  std::vector<double> q(h.num_dofs());
  for (int d = 0; d < h.num_dofs(); ++d)
    q[d] = h.dof_mid(d);
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  std::vector<Pose> poses(h.num_links());
  fk_link_poses(h, base, q.data(), poses.data());
  std::vector<Vec3> world(m);
  for (int64_t i = 0; i < m; ++i) world[i] = poses[cand_link[i]].apply(cand_local[i]);
  const int64_t k = std::min(n, m);
  std::vector<double> dmin(m, INFINITY);
  std::vector<int64_t> chosen;
  chosen.reserve(k);
  int64_t cur = 0;
  if (m == k) {  // nothing to select from
    for (int64_t i = 0; i < m; ++i) chosen.push_back(i);
  }
  for (int64_t s = 0; s < k && m > k; ++s) {
    chosen.push_back(cur);
    int64_t best = 0;
    double bestd = -1;
    for (int64_t i = 0; i < m; ++i) {
      const double d = (world[i] - world[cur]).squaredNorm();
      if (d < dmin[i]) dmin[i] = d;
      if (dmin[i] > bestd) {
        bestd = dmin[i];
        best = i;
      }
    }
    cur = best;
  }
  // Grouped by link, and within a link in Morton (Z-curve) order of position: neighbours
  // in the list are neighbours on the surface, so the kernels that walk the points read
  // nearby SDF cells one after another and see runs of points alike (in contact or not).
  std::vector<Vec3> lo(h.num_links(), Vec3::Constant(INFINITY)), hi(h.num_links(), Vec3::Constant(-INFINITY));
  for (int64_t i : chosen) {
    lo[cand_link[i]] = lo[cand_link[i]].cwiseMin(cand_local[i]);
    hi[cand_link[i]] = hi[cand_link[i]].cwiseMax(cand_local[i]);
  }
  std::vector<uint64_t> code(m, 0);
  for (int64_t i : chosen) {
    const int l = cand_link[i];
    const double ext = std::max((hi[l] - lo[l]).maxCoeff(), 1e-12);
    uint64_t c = 0;
    for (int a = 0; a < 3; ++a) {
      const uint64_t v = uint64_t(std::min(1023.0, std::max(0.0, (cand_local[i][a] - lo[l][a]) / ext * 1023.0)));
      for (int b = 0; b < 10; ++b) c |= ((v >> b) & 1) << (3 * b + a);
    }
    code[i] = c;
  }
  std::sort(chosen.begin(), chosen.end(), [&](int64_t a, int64_t b) {
    return cand_link[a] != cand_link[b] ? cand_link[a] < cand_link[b] : (code[a] != code[b] ? code[a] < code[b] : a < b);
  });
  for (int64_t i : chosen) {
    h.point_local.push_back(cand_local[i]);
    h.point_normal.push_back(cand_normal[i]);
    h.point_link.push_back(cand_link[i]);
  }
  for (int l = 0; l < h.num_links(); ++l)
    h.link_point_begin[l + 1] = h.link_point_begin[l] + int(std::count(h.point_link.begin(), h.point_link.end(), l));
  const size_t np = h.point_local.size();
  h.point_local_soa.resize(3 * np);
  for (size_t i = 0; i < np; ++i)
    for (int a = 0; a < 3; ++a) h.point_local_soa[a * np + i] = h.point_local[i][a];
}

}  // namespace

std::string resolve_uri(const std::string& uri, const std::string& urdf_dir,
                        const std::vector<std::string>& package_dirs) {
  const std::string pkg_prefix = "package://", file_prefix = "file://";
  if (uri.compare(0, pkg_prefix.size(), pkg_prefix) == 0) {
    const std::string rest = uri.substr(pkg_prefix.size());
    const size_t slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string sub = slash == std::string::npos ? "" : rest.substr(slash + 1);
    std::vector<std::string> dirs = package_dirs;
    if (const char* env = std::getenv("ROS_PACKAGE_PATH"))
      for (auto& d : split_paths(env)) dirs.push_back(d);
    // Installed description packages: ROS 2 / CMake prefixes and the system share folders.
    for (const char* var : {"AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"})
      if (const char* env = std::getenv(var))
        for (auto& d : split_paths(env)) dirs.push_back(d);
    dirs.push_back("/usr/local/share");
    dirs.push_back("/usr/share");
    std::vector<std::string> tried;
    for (const auto& d : dirs) {
      // d may be the package itself, a folder holding the package, or a share/ folder.
      const fs::path cands[] = {fs::path(d) / sub, fs::path(d) / pkg / sub, fs::path(d) / "share" / pkg / sub};
      for (const auto& c : cands) {
        if (c == cands[0] && fs::path(d).filename() != pkg) continue;
        tried.push_back(c.string());
        std::error_code ec;
        if (fs::is_regular_file(c, ec)) return c.string();
      }
    }
    // Last resort: the package folder next to or above the URDF (common layout).
    for (fs::path p = fs::path(urdf_dir); !p.empty(); p = p.parent_path()) {
      std::error_code ec;
      if (p.filename() == pkg && fs::is_regular_file(p / sub, ec)) return (p / sub).string();
      if (fs::is_regular_file(p / pkg / sub, ec)) return (p / pkg / sub).string();
      if (p == p.parent_path()) break;
    }
    std::string msg = "cannot resolve '" + uri + "': package '" + pkg + "' not found";
    if (tried.empty()) msg += " (no package_dirs given and ROS_PACKAGE_PATH unset)";
    else msg += " (looked in " + std::to_string(dirs.size()) + " package dirs)";
    fail(GRASPD_ERR_IO, msg);
  }
  std::string path = uri;
  if (path.compare(0, file_prefix.size(), file_prefix) == 0) path = path.substr(file_prefix.size());
  fs::path p(path);
  if (p.is_relative() && !urdf_dir.empty()) p = fs::path(urdf_dir) / p;
  return p.string();
}

std::unique_ptr<HandModel> build_hand(const UrdfModel& urdf, const std::string& urdf_dir,
                                      const HandOptions& opts) {
  if (opts.n_points < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "n_points must be >= 0");
  std::map<std::string, int> link_index;
  for (size_t i = 0; i < urdf.links.size(); ++i) {
    if (!link_index.emplace(urdf.links[i].name, int(i)).second)
      fail(GRASPD_ERR_INVALID_MODEL, "URDF defines link '", urdf.links[i].name, "' twice");
  }
  // parent joint of each link; children lists
  std::vector<int> parent_joint(urdf.links.size(), -1);
  std::vector<std::vector<int>> child_joints(urdf.links.size());
  std::map<std::string, int> joint_index;
  for (size_t j = 0; j < urdf.joints.size(); ++j) {
    const UrdfJoint& J = urdf.joints[j];
    if (!joint_index.emplace(J.name, int(j)).second)
      fail(GRASPD_ERR_INVALID_MODEL, "URDF defines joint '", J.name, "' twice");
    auto p = link_index.find(J.parent), c = link_index.find(J.child);
    if (p == link_index.end())
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' names parent link '", J.parent, "', which does not exist");
    if (c == link_index.end())
      fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' names child link '", J.child, "', which does not exist");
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
      cur = link_index.at(urdf.joints[parent_joint[cur]].parent);
    }
  }
  int root;
  if (!opts.base_link.empty()) {
    auto it = link_index.find(opts.base_link);
    if (it == link_index.end())
      fail(GRASPD_ERR_INVALID_MODEL, "base_link '", opts.base_link, "' is not a link of the URDF");
    root = it->second;
  } else {
    if (roots.size() > 1)
      fail(GRASPD_ERR_INVALID_MODEL, "URDF has ", roots.size(), " root links ('", urdf.links[roots[0]].name,
           "', '", urdf.links[roots[1]].name, "', ...): it is not one tree");
    root = roots[0];
  }

  auto h = std::make_unique<HandModel>();
  h->name = urdf.name;
  // Breadth-first order of the subtree below root.
  std::vector<int> order{root};
  std::vector<int> new_index(urdf.links.size(), -1);
  new_index[root] = 0;
  std::vector<int> joint_of_link{-1};
  for (size_t k = 0; k < order.size(); ++k)
    for (int j : child_joints[order[k]]) {
      const int c = link_index.at(urdf.joints[j].child);
      new_index[c] = int(order.size());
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
    if (new_index[link_index.at(J.child)] <= 0) continue;
    dof_of_joint[j] = h->num_dofs();
    h->dof_names.push_back(J.name);
    h->dof_lower.push_back(J.lower);
    h->dof_upper.push_back(J.upper);
  }
  for (size_t k = 0; k < order.size(); ++k) {
    h->link_names.push_back(urdf.links[order[k]].name);
    h->link_parent.push_back(k == 0 ? -1 : new_index[link_index.at(urdf.joints[joint_of_link[k]].parent)]);
    if (k == 0) continue;
    const UrdfJoint& J = urdf.joints[joint_of_link[k]];
    HandJoint hj;
    hj.name = J.name;
    hj.type = J.type;
    hj.origin = J.origin;
    hj.axis = J.axis;
    hj.lower = J.lower;
    hj.upper = J.upper;
    if (J.type != UrdfJoint::Fixed) {
      // Follow mimic chains to the driving dof, composing the affine maps.
      const UrdfJoint* cur = &J;
      double mult = 1, off = 0;
      for (size_t steps = 0; !cur->mimic_joint.empty(); ++steps) {
        auto it = joint_index.find(cur->mimic_joint);
        if (it == joint_index.end())
          fail(GRASPD_ERR_INVALID_MODEL, "joint '", cur->name, "' mimics joint '", cur->mimic_joint, "', which does not exist");
        if (steps > urdf.joints.size())
          fail(GRASPD_ERR_INVALID_MODEL, "mimic joints form a cycle at joint '", J.name, "'");
        off = mult * cur->mimic_offset + off;
        mult = mult * cur->mimic_multiplier;
        cur = &urdf.joints[it->second];
        if (cur->type == UrdfJoint::Fixed)
          fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' mimics fixed joint '", cur->name, "'");
      }
      hj.is_mimic = !J.mimic_joint.empty();
      hj.multiplier = mult;
      hj.offset = off;
      hj.dof = dof_of_joint[&*cur - &urdf.joints[0]];
      if (hj.dof < 0)
        fail(GRASPD_ERR_INVALID_MODEL, "joint '", J.name, "' mimics joint '", cur->name,
             "', which is outside the hand below base_link");
    }
    h->joints.push_back(hj);
  }
  // Geometry.
  h->link_mesh.resize(order.size());
  h->link_shapes.resize(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const UrdfLink& L = urdf.links[order[k]];
    for (const auto& g : opts.visual ? L.visual : L.collision) {
      HandModel::LinkShape s;
      s.geometry = g;
      s.face_begin = int64_t(h->link_mesh[k].faces.size());
      s.vertex_begin = int64_t(h->link_mesh[k].vertices.size());
      h->link_mesh[k].append(geometry_mesh(g, urdf_dir, opts.package_dirs, L.name));
      s.face_end = int64_t(h->link_mesh[k].faces.size());
      s.vertex_end = int64_t(h->link_mesh[k].vertices.size());
      h->link_shapes[k].push_back(s);
    }
  }
  sample_points(*h, opts.n_points, opts.seed);
  // Per-link SDFs for self-collision (links whose geometry encloses a volume).
  h->link_sdf.resize(order.size());
  const int64_t res = opts.link_sdf_resolution > 0 ? opts.link_sdf_resolution : 24;
  for (size_t k = 0; k < order.size(); ++k) {
    if (h->link_mesh[k].faces.empty()) continue;
    Vec3 lo, hi;
    h->link_mesh[k].bounds(lo, hi);
    try {
      h->link_sdf[k] = std::make_unique<SdfGrid>(build_sdf(h->link_mesh[k], res, 0.1 * (hi - lo).maxCoeff()));
    } catch (const Error&) {
      h->link_sdf[k].reset();  // open or degenerate link geometry: no SDF, no pairs against it
    }
  }
  // Self-collision pairs: merge links joined by fixed joints into bodies; skip
  // pairs within a body or between parent and child bodies.
  std::vector<int> body(order.size());
  for (size_t k = 0; k < order.size(); ++k)
    body[k] = (k > 0 && h->joints[k - 1].type == UrdfJoint::Fixed) ? body[h->link_parent[k]] : int(k);
  std::vector<int> body_parent(order.size(), -1);
  for (size_t k = 1; k < order.size(); ++k)
    if (body[k] == int(k)) body_parent[k] = body[h->link_parent[k]];
  for (int a = 0; a < h->num_links(); ++a)
    for (int b = 0; b < h->num_links(); ++b) {
      if (a == b || !h->link_sdf[b] || h->link_point_begin[a + 1] == h->link_point_begin[a]) continue;
      const int ba = body[a], bb = body[b];
      if (ba == bb || body_parent[ba] == bb || body_parent[bb] == ba) continue;
      h->collision_pairs.emplace_back(a, b);
    }
  // Like MoveIt's "default" collisions: pairs already touching at the rest pose
  // (joints mid-range) are part of the design (overlapping collision boxes), not
  // self-collision; drop them.
  {
    std::vector<double> q(h->num_dofs());
    for (int d = 0; d < h->num_dofs(); ++d)
      q[d] = h->dof_mid(d);
    const double base[7] = {0, 0, 0, 0, 0, 0, 1};
    std::vector<Pose> poses(h->num_links());
    fk_link_poses(*h, base, q.data(), poses.data());
    std::vector<std::pair<int, int>> kept;
    for (const auto& pr : h->collision_pairs) {
      const SdfGrid& g = *h->link_sdf[pr.second];
      const Pose rel = poses[pr.second].inverse() * poses[pr.first];
      bool touching = false;
      for (int i = h->link_point_begin[pr.first]; i < h->link_point_begin[pr.first + 1] && !touching; ++i) {
        Vec3 gr;
        touching = sdf_eval(g, rel.apply(h->point_local[i]), gr, nullptr) < 0;
      }
      if (!touching) kept.push_back(pr);
    }
    h->collision_pairs.swap(kept);
  }
  // Bounding spheres (box centre, farthest point) for the self-collision broad phase.
  auto sphere = [](const std::vector<Vec3>& pts, Vec3& c, double& r) {
    c = Vec3::Zero();
    r = 0;
    if (pts.empty()) return;
    Vec3 lo = pts[0], hi = pts[0];
    for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    c = 0.5 * (lo + hi);
    for (const Vec3& p : pts) r = std::max(r, (p - c).norm());
    r *= 1 + 1e-9;
  };
  const int nl = h->num_links();
  h->point_sphere_center.resize(nl);
  h->point_sphere_radius.resize(nl);
  h->geom_sphere_center.resize(nl);
  h->geom_sphere_radius.resize(nl);
  for (int l = 0; l < nl; ++l) {
    const std::vector<Vec3> pts(h->point_local.begin() + h->link_point_begin[l],
                                h->point_local.begin() + h->link_point_begin[l + 1]);
    sphere(pts, h->point_sphere_center[l], h->point_sphere_radius[l]);
    sphere(h->link_mesh[l].vertices, h->geom_sphere_center[l], h->geom_sphere_radius[l]);
  }
  h->link_chunk_begin.assign(nl + 1, 0);
  for (int l = 0; l < nl; ++l) {
    for (int i = h->link_point_begin[l]; i < h->link_point_begin[l + 1]; i += HandModel::kPointChunk) {
      const int e = std::min(i + HandModel::kPointChunk, h->link_point_begin[l + 1]);
      const std::vector<Vec3> pts(h->point_local.begin() + i, h->point_local.begin() + e);
      Vec3 c;
      double r;
      sphere(pts, c, r);
      h->chunk_begin.push_back(i);
      h->chunk_link.push_back(l);
      h->chunk_center.push_back(c);
      h->chunk_radius.push_back(r);
    }
    h->link_chunk_begin[l + 1] = int(h->chunk_link.size());
  }
  h->chunk_begin.push_back(h->num_points());
  return h;
}

}  // namespace graspd
