// The immutable hand model built from a URDF subtree: kinematic tree, link
// geometry, surface contact points, per-link SDFs and self-collision pairs.
#pragma once
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/math.hpp"
#include "kinematics/resolve_uri.hpp"
#include "kinematics/urdf.hpp"
#include "mesh/mesh.hpp"
#include "sdf/grid.hpp"

namespace graspd {

struct HandJoint {              // the joint that moves link (index + 1)
  std::string name;
  UrdfJoint::Type type = UrdfJoint::Fixed;
  Pose origin;                  // joint frame in the parent link frame
  Vec3 axis = Vec3::UnitX();    // unit, joint frame (== child link frame)
  int dof = -1;                 // index into q, -1 for fixed joints
  double multiplier = 1, offset = 0;  // value = multiplier * q[dof] + offset
  bool is_mimic = false;
  double lower = 0, upper = 0;  // URDF limits of this joint
};

using LinkPair = std::pair<std::string, std::string>;  // two link names

struct HandOptions {
  std::string base_link;        // empty = URDF root
  bool visual = false;          // geometry: collision (false) or visual (true)
  int64_t n_points = 3000;
  uint64_t seed = 0;
  std::vector<std::string> package_dirs;
  int64_t link_sdf_resolution = 24;
  std::vector<LinkPair> extra_collision_pairs;   // self-collision pairs always checked
  std::vector<LinkPair> remove_collision_pairs;  // self-collision pairs never checked
  double self_collision_margin = 2e-3;           // [m] >= 0, HandModel::self_collision_margin
};

struct HandModel {
  std::string name;
  // Links in topological order (root first): link_parent[i] < i for i > 0.
  std::vector<std::string> link_names;  // (nl)
  std::vector<int> link_parent;         // (nl), -1 for the root
  std::vector<HandJoint> joints;        // (nl - 1): joints[i - 1] moves link i
  std::vector<TriMesh> link_mesh;       // (nl) geometry in the link frame (may be empty)
  // The URDF geometry elements behind each link_mesh, in order: what each is (a box, a
  // sphere, ...) and which of the link's faces and vertices it became.
  struct LinkShape {
    UrdfGeometry geometry;           // as parsed (origin: geometry frame in the link frame)
    int64_t face_begin = 0, face_end = 0, vertex_begin = 0, vertex_end = 0;
  };
  std::vector<std::vector<LinkShape>> link_shapes;  // (nl)
  std::vector<std::unique_ptr<SdfGrid>> link_sdf;  // (nl) or null
  // Degrees of freedom: movable, non-mimic joints in URDF order.
  std::vector<std::string> dof_names;   // (nd)
  std::vector<double> dof_lower, dof_upper;  // (nd) [rad or m]
  // Contact points, grouped by link (point_link is non-decreasing).
  std::vector<Vec3> point_local;        // (np) [m] in link frames
  std::vector<double> point_local_soa;  // (3 x np) the same as x, y, z arrays (np each), for kernels in lanes
  std::vector<Vec3> point_normal;       // (np) outward unit normals, link frames
  std::vector<int> point_link;          // (np)
  std::vector<int> link_point_begin;    // (nl + 1): points of link l are [begin[l], begin[l+1])
  // The self-collision pairs, each unordered pair once (a < b): links of different,
  // non-adjacent bodies not overlapping by design, plus and minus the user's
  // (kinematics/self_collision.hpp); independent of the contact points.
  std::vector<std::pair<int, int>> link_pairs;
  // Their directions the loss tests: (a, b) = contact points of a against the SDF of b.
  std::vector<std::pair<int, int>> collision_pairs;
  // [m] self-collision acts on a point of a closer than this to link b (phi_b < margin),
  // so overlaps between the sampled points are pushed out too; pairs are pruned with it.
  double self_collision_margin = 2e-3;
  // Bounding spheres in link frames (broad phase of self-collision): of each link's contact
  // points and of its geometry (the inside of its SDF).
  std::vector<Vec3> point_sphere_center, geom_sphere_center;  // (nl) [m]
  std::vector<double> point_sphere_radius, geom_sphere_radius;  // (nl) [m]
  // Finer: runs of kPointChunk consecutive points of a link (neighbours on the surface, as
  // the points are in Morton order per link), chunk c = points [chunk_begin[c],
  // chunk_begin[c + 1]), link chunk_link[c], bounding sphere in that link's frame.
  static constexpr int kPointChunk = 16;
  std::vector<int> chunk_begin, chunk_link;   // (nc + 1), (nc)
  std::vector<Vec3> chunk_center;             // (nc) [m]
  std::vector<double> chunk_radius;           // (nc) [m]
  std::vector<int> link_chunk_begin;          // (nl + 1): chunks of link l

  int num_links() const { return int(link_names.size()); }
  int num_dofs() const { return int(dof_names.size()); }
  int num_points() const { return int(point_local.size()); }
  // Middle of dof j's range [rad or m]: the rest pose and the range loss's centre. An
  // unbounded side (a continuous joint, infinite limits) makes it 0.
  double dof_mid(int j) const {
    const double lo = dof_lower[size_t(j)], hi = dof_upper[size_t(j)];
    return std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.0;
  }
  double joint_value(int link, const double* q) const {
    const HandJoint& j = joints[link - 1];
    return j.dof < 0 ? 0.0 : j.multiplier * q[j.dof] + j.offset;
  }
};

// Builds the model; urdf_dir resolves relative mesh paths. In order: the tree
// (hand_tree), link meshes and SDFs (link_geometry), contact points (contact_points),
// the self-collision index (self_collision).
std::unique_ptr<HandModel> build_hand(const UrdfModel& urdf, const std::string& urdf_dir,
                                      const HandOptions& opts);

}  // namespace graspd
