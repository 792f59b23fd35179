#include "kinematics/link_geometry.hpp"

#include <array>
#include <cmath>
#include <map>

#include "common/error.hpp"
#include "common/parallel.hpp"
#include "mesh/mesh_query.hpp"
#include "kinematics/resolve_uri.hpp"

namespace graspd {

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

void build_link_geometry(const UrdfModel& urdf, const std::vector<int>& urdf_link, const std::string& urdf_dir,
                         const std::vector<std::string>& package_dirs, bool visual, HandModel& h) {
  h.link_mesh.resize(urdf_link.size());
  h.link_shapes.resize(urdf_link.size());
  for (size_t k = 0; k < urdf_link.size(); ++k) {
    const UrdfLink& L = urdf.links[size_t(urdf_link[k])];
    // A link with no <collision> element falls back to its <visual> ones (docs/kinematics.md).
    const std::vector<UrdfGeometry>& elements = visual || L.collision.empty() ? L.visual : L.collision;
    for (const auto& g : elements) {
      HandModel::LinkShape s;
      s.geometry = g;
      s.face_begin = int64_t(h.link_mesh[k].faces.size());
      s.vertex_begin = int64_t(h.link_mesh[k].vertices.size());
      h.link_mesh[k].append(geometry_mesh(g, urdf_dir, package_dirs, L.name));
      s.face_end = int64_t(h.link_mesh[k].faces.size());
      s.vertex_end = int64_t(h.link_mesh[k].vertices.size());
      h.link_shapes[k].push_back(s);
    }
  }
}

// Connected components of a mesh's faces, vertices welded by position (a loader may give each
// triangle its own corners): more than one means parts that ray parity may sign wrongly.
int64_t welded_components(const TriMesh& m) {
  std::map<std::array<double, 3>, int> weld;
  std::vector<int> id(m.vertices.size());
  for (size_t v = 0; v < m.vertices.size(); ++v)
    id[v] = weld.emplace(std::array<double, 3>{m.vertices[v].x(), m.vertices[v].y(), m.vertices[v].z()}, int(weld.size()))
                .first->second;
  std::vector<int> parent(weld.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
  auto root = [&](int a) {
    while (parent[size_t(a)] != a) a = parent[size_t(a)] = parent[size_t(parent[size_t(a)])];
    return a;
  };
  for (const auto& f : m.faces)
    for (int e = 1; e < 3; ++e) parent[size_t(root(id[size_t(f[e])]))] = root(id[size_t(f[0])]);
  std::vector<char> seen(parent.size(), 0);
  int64_t n = 0;
  for (const auto& f : m.faces) {
    const int r = root(id[size_t(f[0])]);
    if (!seen[size_t(r)]) seen[size_t(r)] = 1, ++n;
  }
  return n;
}

// A link's SDF signed by the generalised winding number of its mesh (|w| > 1/2 inside, either
// winding order) instead of build_sdf's ray parity, for a mesh of several parts or with holes:
// links are often several overlapping closed parts (a box and a sphere, a palm block with parts
// inside it: parity says "outside" where two overlap) with open pieces among them (rays
// through those cast no vote). The distances stay build_sdf's (to the nearest triangle). Nodes
// outside the mesh's box are outside.
void sign_by_winding(const TriMesh& mesh, SdfGrid& g) {
  const MeshQuery Q(mesh);
  Vec3 lo, hi;
  mesh.bounds(lo, hi);
  const int64_t N = g.dims[0] * g.dims[1] * g.dims[2];
#pragma omp parallel for num_threads(num_threads()) schedule(dynamic, 256)
  for (int64_t id = 0; id < N; ++id) {
    const int64_t i = id % g.dims[0], j = (id / g.dims[0]) % g.dims[1], k = id / (g.dims[0] * g.dims[1]);
    const Vec3 p = g.node(i, j, k);
    const bool in = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all() && std::abs(Q.winding_number(p)) > 0.5;
    const float v = std::abs(g.values[size_t(id)]);
    g.values[size_t(id)] = in ? -v : v;
  }
}

void build_link_sdfs(int64_t resolution, HandModel& h) {
  h.link_sdf.resize(size_t(h.num_links()));
  for (size_t k = 0; k < h.link_sdf.size(); ++k) {
    if (h.link_mesh[k].faces.empty()) continue;
    Vec3 lo, hi;
    h.link_mesh[k].bounds(lo, hi);
    try {
      h.link_sdf[k] = std::make_unique<SdfGrid>(build_sdf(h.link_mesh[k], resolution, 0.1 * (hi - lo).maxCoeff()));
      if (h.link_sdf[k]->unreliable_line_fraction > 0 || welded_components(h.link_mesh[k]) > 1)
        sign_by_winding(h.link_mesh[k], *h.link_sdf[k]);
    } catch (const Error&) {
      h.link_sdf[k].reset();  // open or degenerate link geometry: no SDF, no pairs against it
    }
  }
}

}  // namespace graspd
