#include "sdf/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_map>

#include "common/error.hpp"

namespace graspd {
namespace {

// What a pixel tells about the rays through it.
constexpr unsigned char kUnknown = 0, kDepth = 1, kBackground = 2;

// Per pixel of a view (H x W): state, kBackground where the view sees through the whole ray
// (with carve: a mask 0, or without masks a missing depth, and no object pixel within 1
// pixel), kDepth where it has a depth to use (without masks any valid depth, with masks valid
// depth inside the mask), else kUnknown (dropout; the 1-pixel band next to the object); and
// nearest, the smallest usable depth within 1 pixel [m] (0: none), so a node counts as seen
// through by depth only in front of the surface around its pixel, not at a silhouette's edge.
void view_evidence(const DepthView& c, bool carve, std::vector<unsigned char>& state, std::vector<float>& nearest) {
  const int64_t H = c.H, W = c.W;
  auto object = [&](int64_t p) { return c.mask ? c.mask[p] != 0 : c.depth[p] > 0; };
  auto usable = [&](int64_t p) { return c.depth[p] > 0 && (!c.mask || c.mask[p] != 0); };
  state.assign(size_t(H * W), kUnknown);
  nearest.assign(size_t(H * W), 0.0f);
  for (int64_t r = 0; r < H; ++r)
    for (int64_t q = 0; q < W; ++q) {
      const int64_t p = r * W + q;
      bool near_object = false;
      float near = INFINITY;
      for (int64_t rr = std::max<int64_t>(0, r - 1); rr <= std::min(H - 1, r + 1); ++rr)
        for (int64_t qq = std::max<int64_t>(0, q - 1); qq <= std::min(W - 1, q + 1); ++qq) {
          const int64_t n = rr * W + qq;
          near_object |= object(n);
          if (usable(n)) near = std::min(near, c.depth[n]);
        }
      nearest[size_t(p)] = std::isfinite(near) ? near : 0.0f;
      if (usable(p)) state[size_t(p)] = kDepth;
      else if (carve && !near_object) state[size_t(p)] = kBackground;
    }
}

}  // namespace

void field_layout(const FusionOptions& o, FusedField& F, double& trunc) {
  if (!o.lo.allFinite() || !o.hi.allFinite() || !((o.hi - o.lo).minCoeff() > 0))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "fusion bounds must be finite with lo < hi on every axis");
  if (o.resolution < 8 || o.resolution > 1024)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "fusion resolution must be in [8, 1024], got ", o.resolution);
  const Vec3 ext = o.hi - o.lo;
  F.h = ext.maxCoeff() / double(o.resolution - 1);
  for (int a = 0; a < 3; ++a) F.dims[a] = std::max<int64_t>(2, int64_t(std::ceil(ext[a] / F.h - 1e-9)) + 1);
  F.origin = o.lo;
  trunc = o.trunc > 0 ? o.trunc : 3 * F.h;
  if (!std::isfinite(trunc)) fail(GRASPD_ERR_INVALID_ARGUMENT, "truncation distance must be finite");
}

namespace {

void setup_field(const FusionOptions& o, FusedField& F, double& trunc) {
  field_layout(o, F, trunc);
  F.f.assign(size_t(F.dims[0] * F.dims[1] * F.dims[2]), float(trunc));
}

inline bool on_boundary(const FusedField& F, int64_t i, int64_t j, int64_t k) {
  return i == 0 || j == 0 || k == 0 || i == F.dims[0] - 1 || j == F.dims[1] - 1 || k == F.dims[2] - 1;
}

inline bool below_plane(const FusionOptions& o, const Vec3& x) {
  return o.has_plane && o.plane_n.dot(x) + o.plane_d < 0;
}

}  // namespace

FusedField fuse_depth(const std::vector<DepthView>& views, const FusionOptions& o) {
  if (views.empty()) fail(GRASPD_ERR_INVALID_ARGUMENT, "fusion needs at least one depth image");
  for (size_t v = 0; v < views.size(); ++v) {
    const DepthView& c = views[v];
    if (!c.depth || c.H <= 0 || c.W <= 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "depth image ", v, " is empty");
    if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) ||
        !std::isfinite(c.cy))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "intrinsics of image ", v, " need positive, finite focal lengths (fx ", c.fx,
           ", fy ", c.fy, ")");
    if (!c.cam_to_obj.R.allFinite() || !c.cam_to_obj.p.allFinite())
      fail(GRASPD_ERR_NON_FINITE, "pose of image ", v, " is not finite");
    if ((c.cam_to_obj.R.transpose() * c.cam_to_obj.R - Mat3::Identity()).norm() > 1e-6)
      fail(GRASPD_ERR_INVALID_ARGUMENT, "pose of image ", v, " has no rotation matrix in its upper-left 3x3");
    int64_t valid = 0;
    for (int64_t p = 0; p < c.H * c.W; ++p) {
      const float d = c.depth[p];
      if (!std::isfinite(d) || d < 0) fail(GRASPD_ERR_NON_FINITE, "depth image ", v, " holds a negative or non-finite value");
      valid += d > 0;
    }
    if (valid == 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "depth image ", v, " has no valid depth (all zero)");
    if ((c.mask != nullptr) != (views[0].mask != nullptr))
      fail(GRASPD_ERR_INVALID_ARGUMENT, "image ", v, (c.mask ? " has" : " has no"), " mask but image 0",
           (c.mask ? " has none" : " has one"), ": give a mask for every image or for none");
  }
  FusedField F;
  double trunc;
  setup_field(o, F, trunc);
  struct Cam {
    Mat3 RT;
    Vec3 t;
  };
  std::vector<Cam> cams(views.size());
  for (size_t v = 0; v < views.size(); ++v) cams[v] = Cam{views[v].cam_to_obj.R.transpose(), views[v].cam_to_obj.p};
  const bool masked = views[0].mask != nullptr, carve = masked || o.missing_is_free;
  std::vector<std::vector<unsigned char>> state(views.size());
  std::vector<std::vector<float>> nearest(views.size());
  for (size_t v = 0; v < views.size(); ++v) view_evidence(views[v], carve, state[v], nearest[v]);
  const int64_t nx = F.dims[0], ny = F.dims[1], nz = F.dims[2];
  // Row by row: along a row of nodes the camera coordinates of each view change by a fixed
  // step, so a node costs a few additions, one reciprocal and one lookup per view.
#pragma omp parallel
  {
    std::vector<double> sum(static_cast<size_t>(nx));
    std::vector<int> cnt(static_cast<size_t>(nx)), hidden(static_cast<size_t>(nx)), through(static_cast<size_t>(nx));
#pragma omp for schedule(dynamic, 1)
    for (int64_t k = 0; k < nz; ++k)
      for (int64_t j = 0; j < ny; ++j) {
        std::fill(sum.begin(), sum.end(), 0.0);
        std::fill(cnt.begin(), cnt.end(), 0);
        std::fill(hidden.begin(), hidden.end(), 0);
        std::fill(through.begin(), through.end(), 0);
        const Vec3 x0 = F.origin + F.h * Vec3(0.0, double(j), double(k));
        for (size_t v = 0; v < views.size(); ++v) {
          const DepthView& c = views[v];
          const Vec3 p0 = cams[v].RT * (x0 - cams[v].t), step = F.h * cams[v].RT.col(0);
          const unsigned char* st = state[v].data();
          const float* nearest_depth = nearest[v].data();
          for (int64_t i = 1; i + 1 < nx; ++i) {
            const Vec3 pc = p0 + double(i) * step;
            if (!(pc.z() > 1e-9)) continue;
            const double iz = 1.0 / pc.z();
            // Pixel c covers u in [c - 1/2, c + 1/2): shift by 1/2 and truncate (no libm call).
            const double cu = c.fx * pc.x() * iz + c.cx + 0.5, rw = c.fy * pc.y() * iz + c.cy + 0.5;
            if (!(cu >= 0 && cu < double(c.W) && rw >= 0 && rw < double(c.H))) continue;
            const int64_t px = int64_t(rw) * c.W + int64_t(cu);
            if (st[px] == kBackground) {  // this view sees through the node
              ++through[size_t(i)];
              continue;
            }
            if (st[px] != kDepth) continue;  // dropout, or the band next to the object: no information
            const double d = c.depth[px] - pc.z();
            if (d < -trunc) {
              ++hidden[size_t(i)];
              continue;
            }
            through[size_t(i)] += nearest_depth[px] - pc.z() > trunc;  // in front of all depth within 1 pixel
            sum[size_t(i)] += std::min(d, trunc);
            ++cnt[size_t(i)];
          }
        }
        for (int64_t i = 0; i < nx; ++i) {
          const Vec3 x = x0 + F.h * Vec3(double(i), 0.0, 0.0);
          float& out = F.f[size_t((k * ny + j) * nx + i)];
          if (on_boundary(F, i, j, k) || below_plane(o, x)) out = float(trunc);
          else if (carve && through[size_t(i)] > 0) out = float(trunc);  // the visual hull
          else if (cnt[size_t(i)] > 0) out = float(sum[size_t(i)] / cnt[size_t(i)]);
          else out = float(hidden[size_t(i)] > 0 ? -trunc : trunc);
        }
      }
  }
  return F;
}

FusedField fuse_points(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const FusionOptions& o) {
  if (points.empty()) fail(GRASPD_ERR_INVALID_ARGUMENT, "fusion needs at least one point");
  if (normals.size() != points.size()) fail(GRASPD_ERR_INVALID_ARGUMENT, "one normal per point is needed");
  FusedField F;
  double trunc;
  setup_field(o, F, trunc);
  const int64_t nx = F.dims[0], ny = F.dims[1], nz = F.dims[2];
  const size_t N = F.f.size();
  // Each node within trunc of a point takes the plane distance n . (x - p) of its closest
  // point (Hoppe et al. 1992): right at edges and corners, where averaging the planes of two
  // faces would not be.
  std::vector<double> sum(N, 0.0), best(N, INFINITY);
  std::vector<int> cnt(N, 0);
  const int64_t reach = int64_t(std::ceil(trunc / F.h));
  for (size_t p = 0; p < points.size(); ++p) {
    const Vec3& x = points[p];
    Vec3 n = normals[p];
    if (!x.allFinite() || !n.allFinite()) fail(GRASPD_ERR_NON_FINITE, "point or normal ", p, " is not finite");
    if (!(n.norm() > 1e-12)) fail(GRASPD_ERR_INVALID_ARGUMENT, "normal ", p, " is zero");
    n.normalize();
    const Vec3 g = (x - F.origin) / F.h;
    const int64_t ci = int64_t(std::floor(g.x())), cj = int64_t(std::floor(g.y())), ck = int64_t(std::floor(g.z()));
    for (int64_t k = std::max<int64_t>(1, ck - reach); k <= std::min(nz - 2, ck + reach + 1); ++k)
      for (int64_t j = std::max<int64_t>(1, cj - reach); j <= std::min(ny - 2, cj + reach + 1); ++j)
        for (int64_t i = std::max<int64_t>(1, ci - reach); i <= std::min(nx - 2, ci + reach + 1); ++i) {
          const Vec3 v = F.origin + F.h * Vec3(double(i), double(j), double(k)) - x;
          const double dist = v.norm();
          if (dist > trunc) continue;
          const size_t id = size_t((k * ny + j) * nx + i);
          if (dist < best[id]) {
            best[id] = dist;
            sum[id] = n.dot(v);
          }
          cnt[id] = 1;
        }
  }
  // Flood fill from the boundary through everything but the surface's inner side.
  std::vector<unsigned char> outside(N, 0);
  std::deque<int64_t> queue;
  auto wall = [&](size_t id) { return cnt[id] > 0 && sum[id] < 0; };  // inner side of the surface
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i)
        if (on_boundary(F, i, j, k)) {
          const size_t id = size_t((k * ny + j) * nx + i);
          outside[id] = 1;
          queue.push_back(int64_t(id));
        }
  while (!queue.empty()) {
    const int64_t id = queue.front();
    queue.pop_front();
    const int64_t i = id % nx, j = (id / nx) % ny, k = id / (nx * ny);
    const int64_t nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
    for (const auto& c : nb) {
      if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= nx || c[1] >= ny || c[2] >= nz) continue;
      const size_t q = size_t((c[2] * ny + c[1]) * nx + c[0]);
      if (outside[q] || wall(q)) continue;
      outside[q] = 1;
      queue.push_back(int64_t(q));
    }
  }
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i) {
        const size_t id = size_t((k * ny + j) * nx + i);
        const Vec3 x = F.origin + F.h * Vec3(double(i), double(j), double(k));
        if (on_boundary(F, i, j, k) || below_plane(o, x)) F.f[id] = float(trunc);
        else if (cnt[id] > 0) F.f[id] = float(sum[id]);
        else F.f[id] = float(outside[id] ? trunc : -trunc);
      }
  return F;
}

TriMesh field_mesh(const FusedField& F) {
  TriMesh m;
  const int64_t nx = F.dims[0], ny = F.dims[1], nz = F.dims[2];
  const uint64_t total = uint64_t(nx * ny * nz);
  std::unordered_map<uint64_t, int> vertex_of;  // grid edge (a, b) -> vertex
  // Values within eps of zero move to +-eps (zeros outside), so every crossing stays at least
  // ~eps / trunc of an edge away from the nodes: no two crossings coincide.
  const double eps = 1e-3 * F.h;
  auto value = [&](int64_t id) {
    const double v = F.f[size_t(id)];
    return std::abs(v) >= eps ? v : (v < 0 ? -eps : eps);
  };
  auto node = [&](int64_t id) -> Vec3 {
    return F.origin + F.h * Vec3(double(id % nx), double((id / nx) % ny), double(id / (nx * ny)));
  };
  auto crossing = [&](int64_t a, int64_t b) {
    if (a > b) std::swap(a, b);
    const uint64_t key = uint64_t(a) * total + uint64_t(b);
    auto it = vertex_of.find(key);
    if (it != vertex_of.end()) return it->second;
    const double fa = value(a), fb = value(b);
    const double t = fa / (fa - fb);
    m.vertices.push_back(node(a) + t * (node(b) - node(a)));
    const int idx = int(m.vertices.size()) - 1;
    vertex_of.emplace(key, idx);
    return idx;
  };
  auto emit = [&](int a, int b, int c, const Vec3& out_dir) {
    const Vec3 n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
    if (n.dot(out_dir) < 0) std::swap(b, c);
    m.faces.emplace_back(a, b, c);
  };
  // Freudenthal (Kuhn) triangulation: 6 tetrahedra around the diagonal 0 -> 7 of each cell,
  // one per axis order; neighbouring cells share their face diagonals.
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int64_t k = 0; k + 1 < nz; ++k)
    for (int64_t j = 0; j + 1 < ny; ++j)
      for (int64_t i = 0; i + 1 < nx; ++i) {
        int64_t corner[8];
        int inside = 0;
        for (int b = 0; b < 8; ++b) {
          corner[b] = ((k + ((b >> 2) & 1)) * ny + (j + ((b >> 1) & 1))) * nx + (i + (b & 1));
          inside += value(corner[b]) < 0;
        }
        if (inside == 0 || inside == 8) continue;
        for (const auto& p : perms) {
          const int bits[4] = {0, 1 << p[0], (1 << p[0]) | (1 << p[1]), 7};
          int64_t v[4] = {0, 0, 0, 0};
          bool in[4] = {false, false, false, false};
          int nin = 0;
          for (int q = 0; q < 4; ++q) {
            v[q] = corner[bits[q]];
            in[q] = value(v[q]) < 0;
            nin += in[q];
          }
          if (nin == 0 || nin == 4) continue;
          Vec3 cin = Vec3::Zero(), cout = Vec3::Zero();
          int ins[4] = {0, 0, 0, 0}, outs[4] = {0, 0, 0, 0}, ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) {
            if (in[q]) cin += node(v[q]), ins[ni++] = q;
            else cout += node(v[q]), outs[no++] = q;
          }
          const Vec3 dir = cout / no - cin / ni;
          if (ni == 1 || ni == 3) {
            const int lone = ni == 1 ? ins[0] : outs[0];
            const int* others = ni == 1 ? outs : ins;
            emit(crossing(v[lone], v[others[0]]), crossing(v[lone], v[others[1]]), crossing(v[lone], v[others[2]]),
                 dir);
          } else {
            const int a = crossing(v[ins[0]], v[outs[0]]), b = crossing(v[ins[1]], v[outs[0]]);
            const int c = crossing(v[ins[1]], v[outs[1]]), d = crossing(v[ins[0]], v[outs[1]]);
            emit(a, b, c, dir);
            emit(a, c, d, dir);
          }
        }
      }
  return m;
}

void render_depth(const MeshQuery& mq, const DepthView& cam, float* depth, float* normals) {
  if (cam.H <= 0 || cam.W <= 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "image size must be positive");
  if (!(cam.fx > 0) || !(cam.fy > 0)) fail(GRASPD_ERR_INVALID_ARGUMENT, "focal lengths must be positive");
  const Mat3& R = cam.cam_to_obj.R;
  const Vec3& o = cam.cam_to_obj.p;
#pragma omp parallel for schedule(dynamic, 4)
  for (int64_t r = 0; r < cam.H; ++r)
    for (int64_t c = 0; c < cam.W; ++c) {
      const int64_t px = r * cam.W + c;
      depth[px] = 0;
      if (normals) normals[3 * px] = normals[3 * px + 1] = normals[3 * px + 2] = 0;
      // The pixel's ray d (camera z = 1 per unit of its parameter): the hit's parameter is its z-depth.
      const Vec3 d = R * Vec3((double(c) - cam.cx) / cam.fx, (double(r) - cam.cy) / cam.fy, 1.0);
      const MeshQuery::Hit hit = mq.ray(o, d, 0.0, INFINITY);
      if (hit.face < 0) continue;
      depth[px] = float(hit.t);
      if (normals) {
        const Vec3 n = R.transpose() * mq.face_normal(hit.face);
        for (int a = 0; a < 3; ++a) normals[3 * px + a] = float(n[a]);
      }
    }
}

}  // namespace graspd
