#include "kinematics/self_collision.hpp"

#include <algorithm>

#include "kinematics/fk.hpp"

namespace graspd {

void bounding_sphere(const std::vector<Vec3>& pts, Vec3& c, double& r) {
  c = Vec3::Zero();
  r = 0;
  if (pts.empty()) return;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  c = 0.5 * (lo + hi);
  for (const Vec3& p : pts) r = std::max(r, (p - c).norm());
  r *= 1 + 1e-9;
}

void build_collision_pairs(HandModel& h) {
  const int nl = h.num_links();
  // Merge links joined by fixed joints into bodies; skip pairs within a body or between
  // parent and child bodies.
  std::vector<int> body(static_cast<size_t>(nl));
  for (int k = 0; k < nl; ++k)
    body[size_t(k)] = (k > 0 && h.joints[size_t(k) - 1].type == UrdfJoint::Fixed) ? body[size_t(h.link_parent[size_t(k)])] : k;
  std::vector<int> body_parent(size_t(nl), -1);
  for (int k = 1; k < nl; ++k)
    if (body[size_t(k)] == k) body_parent[size_t(k)] = body[size_t(h.link_parent[size_t(k)])];
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < nl; ++a)
    for (int b = 0; b < nl; ++b) {
      if (a == b || !h.link_sdf[size_t(b)] || h.link_point_begin[size_t(a) + 1] == h.link_point_begin[size_t(a)]) continue;
      const int ba = body[size_t(a)], bb = body[size_t(b)];
      if (ba == bb || body_parent[size_t(ba)] == bb || body_parent[size_t(bb)] == ba) continue;
      pairs.emplace_back(a, b);
    }
  // Pairs already touching at the rest pose (joints mid-range) are part of the design
  // (overlapping collision boxes), not self-collision: drop them.
  const std::vector<Pose> poses = rest_link_poses(h);
  h.collision_pairs.clear();
  for (const auto& pr : pairs) {
    const SdfGrid& g = *h.link_sdf[size_t(pr.second)];
    const Pose rel = poses[size_t(pr.second)].inverse() * poses[size_t(pr.first)];
    bool touching = false;
    for (int i = h.link_point_begin[size_t(pr.first)]; i < h.link_point_begin[size_t(pr.first) + 1] && !touching; ++i) {
      Vec3 gr;
      touching = sdf_eval(g, rel.apply(h.point_local[size_t(i)]), gr, nullptr) < 0;
    }
    if (!touching) h.collision_pairs.push_back(pr);
  }
}

void build_bounding_spheres(HandModel& h) {
  const int nl = h.num_links();
  h.point_sphere_center.resize(size_t(nl));
  h.point_sphere_radius.resize(size_t(nl));
  h.geom_sphere_center.resize(size_t(nl));
  h.geom_sphere_radius.resize(size_t(nl));
  for (int l = 0; l < nl; ++l) {
    const std::vector<Vec3> pts(h.point_local.begin() + h.link_point_begin[size_t(l)],
                                h.point_local.begin() + h.link_point_begin[size_t(l) + 1]);
    bounding_sphere(pts, h.point_sphere_center[size_t(l)], h.point_sphere_radius[size_t(l)]);
    bounding_sphere(h.link_mesh[size_t(l)].vertices, h.geom_sphere_center[size_t(l)], h.geom_sphere_radius[size_t(l)]);
  }
  // Runs of kPointChunk consecutive points of a link (neighbours on the surface).
  h.chunk_begin.clear();
  h.chunk_link.clear();
  h.chunk_center.clear();
  h.chunk_radius.clear();
  h.link_chunk_begin.assign(size_t(nl) + 1, 0);
  for (int l = 0; l < nl; ++l) {
    for (int i = h.link_point_begin[size_t(l)]; i < h.link_point_begin[size_t(l) + 1]; i += HandModel::kPointChunk) {
      const int e = std::min(i + HandModel::kPointChunk, h.link_point_begin[size_t(l) + 1]);
      const std::vector<Vec3> pts(h.point_local.begin() + i, h.point_local.begin() + e);
      Vec3 c;
      double r;
      bounding_sphere(pts, c, r);
      h.chunk_begin.push_back(i);
      h.chunk_link.push_back(l);
      h.chunk_center.push_back(c);
      h.chunk_radius.push_back(r);
    }
    h.link_chunk_begin[size_t(l) + 1] = int(h.chunk_link.size());
  }
  h.chunk_begin.push_back(h.num_points());
}

}  // namespace graspd
