#include "kinematics/contact_points.hpp"

#include <algorithm>

#include "common/error.hpp"
#include "common/rng.hpp"
#include "kinematics/fk.hpp"
#include "mesh/sample_surface.hpp"

namespace graspd {
void sample_contact_points(int64_t n, uint64_t seed, HandModel& h) {
  h.point_local.clear();
  h.point_normal.clear();
  h.point_link.clear();
  h.point_local_soa.clear();
  std::vector<SurfaceTriangle> tris;
  for (int l = 0; l < h.num_links(); ++l) {
    const auto& V = h.link_mesh[size_t(l)].vertices;
    for (const auto& f : h.link_mesh[size_t(l)].faces) tris.push_back({V[f[0]], V[f[1]], V[f[2]], l});
  }
  const SurfaceSampler sampler(std::move(tris));
  h.link_point_begin.assign(size_t(h.num_links()) + 1, 0);
  if (n == 0) return;
  if (sampler.empty() || !(sampler.total_area() > 0))
    fail(GRASPD_ERR_INVALID_MESH, "hand '", h.name, "' has no link geometry to place contact points on");
  Rng rng(seed);
  // Farthest-point selection costs n x m distance evaluations: up to 20,000 points it
  // picks from 8 n candidates; beyond that the stratified samples are kept as they are.
  constexpr int64_t kMaxSelected = 20000;
  const int64_t m = n <= kMaxSelected ? 8 * n : n;
  std::vector<Vec3> cand_local(static_cast<size_t>(m)), cand_normal(static_cast<size_t>(m));
  std::vector<int> cand_link(static_cast<size_t>(m));
  for (int64_t i = 0; i < m; ++i) {
    const SurfacePoint p = sampler.sample((double(i) + rng.uniform()) / double(m), rng);
    cand_local[size_t(i)] = p.position;
    cand_normal[size_t(i)] = p.normal;
    cand_link[size_t(i)] = int(p.source);
  }
  const std::vector<Pose> poses = rest_link_poses(h);
  std::vector<Vec3> world(static_cast<size_t>(m));
  for (int64_t i = 0; i < m; ++i) world[size_t(i)] = poses[size_t(cand_link[size_t(i)])].apply(cand_local[size_t(i)]);
  std::vector<int64_t> chosen = farthest_point_selection(world, std::min(n, m));
  // Grouped by link, and within a link in Morton (Z-curve) order of position: neighbours
  // in the list are neighbours on the surface, so the kernels that walk the points read
  // nearby SDF cells one after another and see runs of points alike (in contact or not).
  std::vector<Vec3> lo(size_t(h.num_links()), Vec3::Constant(INFINITY)), hi(size_t(h.num_links()), Vec3::Constant(-INFINITY));
  for (int64_t i : chosen) {
    const size_t l = size_t(cand_link[size_t(i)]);
    lo[l] = lo[l].cwiseMin(cand_local[size_t(i)]);
    hi[l] = hi[l].cwiseMax(cand_local[size_t(i)]);
  }
  std::vector<uint64_t> code(static_cast<size_t>(m), 0);
  for (int64_t i : chosen) {
    const size_t l = size_t(cand_link[size_t(i)]);
    code[size_t(i)] = morton_code(cand_local[size_t(i)], lo[l], std::max((hi[l] - lo[l]).maxCoeff(), 1e-12));
  }
  std::sort(chosen.begin(), chosen.end(), [&](int64_t a, int64_t b) {
    const int la = cand_link[size_t(a)], lb = cand_link[size_t(b)];
    return la != lb ? la < lb : (code[size_t(a)] != code[size_t(b)] ? code[size_t(a)] < code[size_t(b)] : a < b);
  });
  for (int64_t i : chosen) {
    h.point_local.push_back(cand_local[size_t(i)]);
    h.point_normal.push_back(cand_normal[size_t(i)]);
    h.point_link.push_back(cand_link[size_t(i)]);
  }
  for (int l = 0; l < h.num_links(); ++l)
    h.link_point_begin[size_t(l) + 1] =
        h.link_point_begin[size_t(l)] + int(std::count(h.point_link.begin(), h.point_link.end(), l));
  const size_t np = h.point_local.size();
  h.point_local_soa.resize(3 * np);
  for (size_t i = 0; i < np; ++i)
    for (int a = 0; a < 3; ++a) h.point_local_soa[size_t(a) * np + i] = h.point_local[i][a];
}

}  // namespace graspd
