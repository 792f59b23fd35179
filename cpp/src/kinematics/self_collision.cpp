#include "kinematics/self_collision.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.hpp"
#include "common/rng.hpp"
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

namespace {

// Links merged into bodies (links joined by fixed joints) and each body's parent body.
struct Bodies {
  std::vector<int> body, parent;  // (nl): body of link, parent body of body (-1 for none)
  bool adjacent(int a, int b) const {
    const int ba = body[size_t(a)], bb = body[size_t(b)];
    return ba == bb || parent[size_t(ba)] == bb || parent[size_t(bb)] == ba;
  }
};

Bodies bodies_of(const HandModel& h) {
  const int nl = h.num_links();
  Bodies B;
  B.body.resize(size_t(nl));
  B.parent.assign(size_t(nl), -1);
  for (int k = 0; k < nl; ++k)
    B.body[size_t(k)] = (k > 0 && h.joints[size_t(k) - 1].type == UrdfJoint::Fixed) ? B.body[size_t(h.link_parent[size_t(k)])] : k;
  for (int k = 1; k < nl; ++k)
    if (B.body[size_t(k)] == k) B.parent[size_t(k)] = B.body[size_t(h.link_parent[size_t(k)])];
  return B;
}

// The configurations a pair (a, b) is tried at: the rest pose; the four corners where the
// dofs moving a relative to b's and b's side of the tree (the joints between their lowest
// common ancestor and each link, mimic joints through their driver) sit at their lower or upper
// limits, the others at rest; and kRandomConfigs seeded uniform draws of all dofs (shared by
// all pairs). An unbounded side reads as -pi or +pi.
constexpr int kRandomConfigs = 11;
double dof_lo(const HandModel& h, int j) { return std::isfinite(h.dof_lower[size_t(j)]) ? h.dof_lower[size_t(j)] : -M_PI; }
double dof_hi(const HandModel& h, int j) { return std::isfinite(h.dof_upper[size_t(j)]) ? h.dof_upper[size_t(j)] : M_PI; }

std::vector<std::vector<double>> random_configurations(const HandModel& h) {
  std::vector<std::vector<double>> qs(kRandomConfigs, std::vector<double>(size_t(h.num_dofs())));
  Rng rng(0x5e1fc011);
  for (auto& q : qs)
    for (int j = 0; j < h.num_dofs(); ++j) q[size_t(j)] = dof_lo(h, j) + rng.uniform() * (dof_hi(h, j) - dof_lo(h, j));
  return qs;
}

// side[j] = 1 for dofs between the common ancestor and a, 2 for those towards b, else 0.
std::vector<int> pair_sides(const HandModel& h, int a, int b) {
  std::vector<char> above_a(size_t(h.num_links()), 0);
  for (int l = a; l >= 0; l = h.link_parent[size_t(l)]) above_a[size_t(l)] = 1;
  int lca = b;
  while (!above_a[size_t(lca)]) lca = h.link_parent[size_t(lca)];
  std::vector<int> side(size_t(h.num_dofs()), 0);
  for (int l = b; l != lca; l = h.link_parent[size_t(l)])
    if (h.joints[size_t(l) - 1].dof >= 0) side[size_t(h.joints[size_t(l) - 1].dof)] = 2;
  for (int l = a; l != lca; l = h.link_parent[size_t(l)])
    if (h.joints[size_t(l) - 1].dof >= 0) side[size_t(h.joints[size_t(l) - 1].dof)] = 1;
  return side;
}

std::vector<std::vector<double>> corner_configurations(const HandModel& h, int a, int b) {
  const std::vector<int> side = pair_sides(h, a, b);
  std::vector<std::vector<double>> qs;
  for (int c = 0; c < 5; ++c) {  // c = 0: the rest pose; 1..4: the corners
    std::vector<double> q(size_t(h.num_dofs()));
    for (int j = 0; j < h.num_dofs(); ++j) {
      const bool upper = side[size_t(j)] == 1 ? (c - 1) & 1 : (c - 1) & 2;
      q[size_t(j)] = c == 0 || side[size_t(j)] == 0 ? h.dof_mid(j) : upper ? dof_hi(h, j) : dof_lo(h, j);
    }
    qs.push_back(std::move(q));
  }
  return qs;
}

// Probe points of each link for the pruning, in its frame, independent of the contact points
// (so the pairs do not move with n_points): the mesh vertices and, for meshes of at most
// kLatticeFaces triangles (boxes, cylinders: few, large faces; spheres and meshes have dense
// vertices), the barycentric lattice (i, j, k) / kLattice of each triangle.
constexpr int kLattice = 4, kLatticeFaces = 200;
std::vector<std::vector<Vec3>> probe_points(const HandModel& h) {
  std::vector<std::vector<Vec3>> out(size_t(h.num_links()));
  for (int l = 0; l < h.num_links(); ++l) {
    const TriMesh& m = h.link_mesh[size_t(l)];
    out[size_t(l)] = m.vertices;
    if (m.faces.size() > size_t(kLatticeFaces)) continue;
    for (const auto& f : m.faces)
      for (int i = 0; i <= kLattice; ++i)
        for (int j = 0; i + j <= kLattice; ++j) {
          const int k = kLattice - i - j;
          if (i == kLattice || j == kLattice || k == kLattice) continue;  // the vertices
          out[size_t(l)].push_back((i * m.vertices[size_t(f[0])] + j * m.vertices[size_t(f[1])] + k * m.vertices[size_t(f[2])]) / kLattice);
        }
  }
  return out;
}

// Whether link a comes within `margin` of link b at these poses: any probe point of a with
// phi_b < margin.
// Links whose probes' bounding spheres (which hold their meshes) are further apart than the
// margin cannot touch: skipped without a query.
struct Probes {
  std::vector<std::vector<Vec3>> points;  // (nl) link frames
  std::vector<Vec3> center;               // (nl) bounding spheres, link frames
  std::vector<double> radius;
};

bool touching(const HandModel& h, const Probes& pr, const std::vector<Pose>& poses, int a, int b, double margin) {
  if ((poses[size_t(a)].apply(pr.center[size_t(a)]) - poses[size_t(b)].apply(pr.center[size_t(b)])).norm() >
      pr.radius[size_t(a)] + pr.radius[size_t(b)] + margin)
    return false;
  const std::vector<std::vector<Vec3>>& probes = pr.points;
  const SdfGrid& g = *h.link_sdf[size_t(b)];
  const Pose rel = poses[size_t(b)].inverse() * poses[size_t(a)];
  Vec3 gr;
  for (const Vec3& v : probes[size_t(a)])
    if (sdf_eval(g, rel.apply(v), gr, nullptr) < margin) return true;
  return false;
}

int link_index(const HandModel& h, const std::string& name, const char* what) {
  for (int l = 0; l < h.num_links(); ++l)
    if (h.link_names[size_t(l)] == name) return l;
  std::string known;
  for (const std::string& n : h.link_names) known += (known.empty() ? "" : ", ") + n;
  fail(GRASPD_ERR_INVALID_ARGUMENT, what, ": no link named '", name, "' in the hand (links: ", known, ")");
}

}  // namespace

void build_collision_pairs(HandModel& h, const std::vector<LinkPair>& add, const std::vector<LinkPair>& remove) {
  const int nl = h.num_links();
  const Bodies B = bodies_of(h);
  // geometric: a has a mesh, b an SDF; testable: a also has contact points (the loss's test)
  auto geometric = [&](int a, int b) { return a != b && h.link_sdf[size_t(b)] && !h.link_mesh[size_t(a)].faces.empty(); };
  auto testable = [&](int a, int b) {
    return geometric(a, b) && h.link_point_begin[size_t(a) + 1] > h.link_point_begin[size_t(a)];
  };
  Probes probes;
  probes.points = probe_points(h);
  probes.center.resize(size_t(nl));
  probes.radius.resize(size_t(nl));
  for (int l = 0; l < nl; ++l) bounding_sphere(probes.points[size_t(l)], probes.center[size_t(l)], probes.radius[size_t(l)]);
  // Candidates: links of different, non-adjacent bodies. Dropped: those touching (closer
  // than the margin) at every one of their pruning configurations, in either direction (design
  // overlap).
  const double base[7] = {0, 0, 0, 0, 0, 0, 1};
  std::vector<std::vector<Pose>> random_poses;
  for (const auto& q : random_configurations(h)) {
    random_poses.emplace_back(size_t(nl));
    fk_link_poses(h, base, q.data(), random_poses.back().data());
  }
  std::vector<Pose> poses(static_cast<size_t>(nl));
  auto touch = [&](const std::vector<Pose>& P, int a, int b) {
    return (geometric(a, b) && touching(h, probes, P, a, b, h.self_collision_margin)) ||
           (geometric(b, a) && touching(h, probes, P, b, a, h.self_collision_margin));
  };
  std::vector<char> keep(size_t(nl) * size_t(nl), 0);  // unordered pair a < b kept
  for (int a = 0; a < nl; ++a)
    for (int b = a + 1; b < nl; ++b) {
      if (B.adjacent(a, b) || (!geometric(a, b) && !geometric(b, a))) continue;
      bool always = true;
      for (const auto& q : corner_configurations(h, a, b)) {
        fk_link_poses(h, base, q.data(), poses.data());
        if (!(always = touch(poses, a, b))) break;
      }
      for (size_t c = 0; c < random_poses.size() && always; ++c) always = touch(random_poses[c], a, b);
      keep[size_t(a) * size_t(nl) + size_t(b)] = !always;
    }
  for (const LinkPair& p : remove) {
    const int a = link_index(h, p.first, "remove_collision_pairs"), b = link_index(h, p.second, "remove_collision_pairs");
    keep[size_t(std::min(a, b)) * size_t(nl) + size_t(std::max(a, b))] = 0;
  }
  for (const LinkPair& p : add) {
    const int a = link_index(h, p.first, "extra_collision_pairs"), b = link_index(h, p.second, "extra_collision_pairs");
    if (a == b) fail(GRASPD_ERR_INVALID_ARGUMENT, "extra_collision_pairs: a link cannot collide with itself ('", p.first, "')");
    if (!geometric(a, b) && !geometric(b, a))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "extra_collision_pairs: ('", p.first, "', '", p.second,
           "') cannot be tested: one link needs geometry and the other a closed mesh (an SDF)");
    keep[size_t(std::min(a, b)) * size_t(nl) + size_t(std::max(a, b))] = 1;
  }
  h.link_pairs.clear();
  for (int a = 0; a < nl; ++a)
    for (int b = a + 1; b < nl; ++b)
      if (keep[size_t(a) * size_t(nl) + size_t(b)]) h.link_pairs.emplace_back(a, b);
  h.collision_pairs.clear();
  for (int a = 0; a < nl; ++a)
    for (int b = 0; b < nl; ++b)
      if (keep[size_t(std::min(a, b)) * size_t(nl) + size_t(std::max(a, b))] && testable(a, b)) h.collision_pairs.emplace_back(a, b);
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
