// The hand's self-collision index: which links' points are tested against which links'
// SDFs, and bounding spheres (per link and per chunk of points) for the broad phase.
#pragma once
#include <vector>

#include "kinematics/hand_model.hpp"

namespace graspd {

// Smallest-box-centred sphere around pts: centre c = the middle of their bounding box,
// radius r = the largest distance to c, enlarged by 1e-9 relative (c = 0, r = 0 for none).
void bounding_sphere(const std::vector<Vec3>& pts, Vec3& c, double& r);

// Fills h.collision_pairs from h.link_sdf, the points and the tree: (a, b) for links a
// with points and b with an SDF, except within a body (links joined by fixed joints), between
// parent and child bodies, and pairs already touching at the rest pose (like MoveIt's
// "default" collisions: overlapping collision shapes by design).
void build_collision_pairs(HandModel& h);

// Fills h.point_sphere_* and geom_sphere_* (nl) and the chunks (chunk_begin, chunk_link,
// chunk_center, chunk_radius, link_chunk_begin) from the points and link meshes.
void build_bounding_spheres(HandModel& h);

}  // namespace graspd
