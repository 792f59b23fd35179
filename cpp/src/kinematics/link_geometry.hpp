// The geometry of a hand's links: the URDF's collision (or visual) elements as one mesh
// per link in the link frame, and per-link SDFs of the links whose geometry is closed.
#pragma once
#include <string>
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

// One URDF geometry element as a mesh in the link frame (primitives are meshed, mesh files
// are loaded through resolve_uri, origin applied). `link` names it in error messages.
TriMesh geometry_mesh(const UrdfGeometry& g, const std::string& urdf_dir,
                      const std::vector<std::string>& package_dirs, const std::string& link);

// Fills h.link_mesh and h.link_shapes (nl each) from the URDF links urdf_link[k] of the
// hand's links k (build_hand_tree's order): collision elements, or visual ones when visual;
// a link with no collision element uses its visual ones either way.
void build_link_geometry(const UrdfModel& urdf, const std::vector<int>& urdf_link, const std::string& urdf_dir,
                         const std::vector<std::string>& package_dirs, bool visual, HandModel& h);

// Fills h.link_sdf (nl): a grid of `resolution` nodes along the longest side, padded by
// 10 % of it, for each link with geometry; null for links without, and for links whose
// geometry encloses no volume (open or degenerate meshes: build_sdf fails).
void build_link_sdfs(int64_t resolution, HandModel& h);

}  // namespace graspd
