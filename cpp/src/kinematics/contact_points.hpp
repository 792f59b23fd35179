// The hand's contact points: spread evenly over the surface of all links at the rest
// pose, grouped by link and in Morton order within a link.
#pragma once
#include <algorithm>
#include <cstdint>

#include "kinematics/hand_model.hpp"

namespace graspd {

// Fills h.point_local, point_local_soa, point_normal, point_link (np = n each) and
// link_point_begin (nl + 1) from h.link_mesh. Area-weighted stratified candidates
// (SurfaceSampler, 8 n of them up to n = 20,000, else n), then farthest-point selection
// of n in the rest pose (rest_link_poses) so the points spread over all links; then
// grouped by link, each link's in Morton (Z-curve) order of position. Deterministic in
// seed. Throws GRASPD_ERR_INVALID_MESH when n > 0 and no link has geometry.
void sample_contact_points(int64_t n, uint64_t seed, HandModel& h);

// Morton (Z-curve) code of a point in the box [lo, lo + ext]^3: 10 bits per axis, interleaved
// (x lowest); neighbours in code order are mostly neighbours in space.
inline uint64_t morton_code(const Vec3& p, const Vec3& lo, double ext) {
  uint64_t c = 0;
  for (int a = 0; a < 3; ++a) {
    const uint64_t v = uint64_t(std::min(1023.0, std::max(0.0, (p[a] - lo[a]) / ext * 1023.0)));
    for (int b = 0; b < 10; ++b) c |= ((v >> b) & 1) << (3 * b + a);
  }
  return c;
}

}  // namespace graspd
