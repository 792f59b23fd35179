#include "kinematics/link_geometry.hpp"

#include "common/error.hpp"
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

void build_link_sdfs(int64_t resolution, HandModel& h) {
  h.link_sdf.resize(size_t(h.num_links()));
  for (size_t k = 0; k < h.link_sdf.size(); ++k) {
    if (h.link_mesh[k].faces.empty()) continue;
    Vec3 lo, hi;
    h.link_mesh[k].bounds(lo, hi);
    try {
      h.link_sdf[k] = std::make_unique<SdfGrid>(build_sdf(h.link_mesh[k], resolution, 0.1 * (hi - lo).maxCoeff()));
    } catch (const Error&) {
      h.link_sdf[k].reset();  // open or degenerate link geometry: no SDF, no pairs against it
    }
  }
}

}  // namespace graspd
