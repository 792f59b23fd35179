// The hand's self-collision index: which links' points are tested against which links'
// SDFs, and bounding spheres (per link and per chunk of points) for the broad phase.
#pragma once
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

// Smallest-box-centred sphere around pts: centre c = the middle of their bounding box,
// radius r = the largest distance to c, enlarged by 1e-9 relative (c = 0, r = 0 for none).
void bounding_sphere(const std::vector<Vec3>& pts, Vec3& c, double& r);

// Fills h.link_pairs (unordered, a < b) and h.collision_pairs (their directions (a, b) with
// contact points on a and an SDF on b) from h.link_sdf, the meshes and the tree. Candidates are
// links of different bodies (links joined by fixed joints merge into one body) that are not
// parent and child bodies, one with a mesh and the other with an SDF. A candidate is dropped
// only when it touches (a probe point of one link's mesh, its vertices and a barycentric lattice
// of 4 per triangle edge on meshes of <= 200 triangles, closer than h.self_collision_margin
// to the other's SDF) at every one of its 16 pruning configurations: the rest pose, the four
// corners where the dofs between the two links' common ancestor and each link sit at their
// lower or upper limits (one side at a time, the other dofs at rest), and 11 seeded uniform
// draws of all dofs (overlapping collision shapes by design). Then `remove` pairs are dropped
// and `add` pairs kept whatever the rule said (by link name, either order). An unknown name, a link paired with itself or an added pair with no
// geometric direction is a GRASPD_ERR_INVALID_ARGUMENT naming it.
void build_collision_pairs(HandModel& h, const std::vector<LinkPair>& add = {}, const std::vector<LinkPair>& remove = {});

// Fills h.point_sphere_* and geom_sphere_* (nl) and the chunks (chunk_begin, chunk_link,
// chunk_center, chunk_radius, link_chunk_begin) from the points and link meshes.
void build_bounding_spheres(HandModel& h);

}  // namespace graspd
