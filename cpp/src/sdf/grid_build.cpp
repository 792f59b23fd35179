// Building a signed distance grid from a triangle mesh.
//
// 1. Narrow band: every triangle visits the nodes of its bounding box grown by
//    kBand cells and keeps, per node, the exact distance and id of the closest
//    triangle (an atomic min over packed (distance, id)). Nodes whose distance is
//    within kBand cells are exact: their true closest triangle visited them.
// 2. Far field: an exact Euclidean feature transform (Felzenszwalb-Huttenlocher,
//    separable, with arg-min) gives every node its nearest band node; the node's
//    distance is the exact distance to that band node's triangle. It is the
//    distance to a real triangle, so never below the truth, and above it by at
//    most sqrt(3) h (docs/sdf.md).
// 3. Sign: rays along the grid lines of all three axes count surface crossings
//    (exact 2-D edge tests with a canonical edge order and symbolic perturbation,
//    so a ray through a shared edge or vertex counts once). A line that crosses
//    an odd number of times passed through a hole and casts no vote; a node is
//    inside when most voting lines say so. Winding order plays no part. A mesh that
//    would be refused (nothing inside, most lines odd) and has repeated triangles (a
//    shell written twice) is voted again with each distinct triangle once.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "common/error.hpp"
#include "common/parallel.hpp"
#include "mesh/triangle_distance.hpp"
#include "sdf/grid.hpp"

namespace graspd {
namespace {

constexpr int kBand = 2;
constexpr uint64_t kEmpty = std::numeric_limits<uint64_t>::max();

inline uint64_t pack(float d, uint32_t tri) {
  uint32_t bits;
  std::memcpy(&bits, &d, 4);
  return (uint64_t(bits) << 32) | tri;
}

// Indices of the triangles whose set of corner positions no earlier triangle has (exact
// comparison of the coordinates), in increasing order.
std::vector<int64_t> distinct_triangles(const std::vector<Vec3>& V, const std::vector<Eigen::Vector3i>& F) {
  using Key = std::array<double, 9>;
  std::vector<std::pair<Key, int64_t>> keys(F.size());
  for (size_t t = 0; t < F.size(); ++t) {
    std::array<Vec3, 3> c = {V[size_t(F[t][0])], V[size_t(F[t][1])], V[size_t(F[t][2])]};
    std::sort(c.begin(), c.end(), [](const Vec3& a, const Vec3& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    Key k;
    for (int m = 0; m < 3; ++m)
      for (int d = 0; d < 3; ++d) k[size_t(3 * m + d)] = c[size_t(m)][d];
    keys[t] = {k, int64_t(t)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int64_t> out;
  out.reserve(F.size());
  for (size_t i = 0; i < keys.size(); ++i)
    if (i == 0 || keys[i].first != keys[i - 1].first) out.push_back(keys[i].second);
  std::sort(out.begin(), out.end());
  return out;
}

inline void atomic_min(std::atomic<uint64_t>& a, uint64_t v) {
  uint64_t cur = a.load(std::memory_order_relaxed);
  while (v < cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}

// Sign of the 2-D edge function of (a -> b) at p with a canonical vertex order, so
// the shared edge of two triangles gives exactly opposite values; zero is broken by
// perturbing p by (eps, eps^2) (simulation of simplicity).
inline int edge_sign(double ax, double ay, double bx, double by, double px, double py) {
  int flip = 1;
  if (ax > bx || (ax == bx && ay > by)) {
    std::swap(ax, bx);
    std::swap(ay, by);
    flip = -1;
  }
  const double e = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  int s;
  if (e > 0) s = 1;
  else if (e < 0) s = -1;
  else {
    // d/d(eps) of e for p + (eps, eps^2): -(by - ay); then (bx - ax) for eps^2.
    const double t = -(by - ay);
    s = t > 0 ? 1 : (t < 0 ? -1 : ((bx - ax) > 0 ? 1 : -1));
  }
  return s * flip;
}

inline double edge_value(double ax, double ay, double bx, double by, double px, double py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

// 1-D squared distance transform with arg-min over f (INT_MAX = no seed).
void dt1d(const int32_t* f, const int32_t* feat, int64_t n, int32_t* out_f, int32_t* out_feat,
          std::vector<int64_t>& v, std::vector<double>& z) {
  v.resize(n);
  z.resize(n + 1);
  int64_t k = -1;
  for (int64_t q = 0; q < n; ++q) {
    if (f[q] == std::numeric_limits<int32_t>::max()) continue;
    const double fq = double(f[q]) + double(q) * double(q);
    double s = -INFINITY;
    while (k >= 0) {
      const int64_t p = v[k];
      s = (fq - (double(f[p]) + double(p) * double(p))) / (2.0 * double(q - p));
      if (s <= z[k]) --k;
      else break;
    }
    ++k;
    v[k] = q;
    z[k] = (k == 0) ? -INFINITY : s;
    z[k + 1] = INFINITY;
  }
  if (k < 0) {
    for (int64_t q = 0; q < n; ++q) {
      out_f[q] = std::numeric_limits<int32_t>::max();
      out_feat[q] = -1;
    }
    return;
  }
  int64_t j = 0;
  for (int64_t q = 0; q < n; ++q) {
    while (z[j + 1] < double(q)) ++j;
    const int64_t p = v[j];
    out_f[q] = static_cast<int32_t>((q - p) * (q - p) + f[p]);
    out_feat[q] = feat[p];
  }
}

struct Crossing {
  int64_t line;
  float s;  // position along the line [cells]
};

}  // namespace

SdfGrid build_sdf(const TriMesh& mesh, int64_t resolution, double padding) {
  validate_mesh(mesh, "object mesh");
  if (resolution < 2 || resolution > 1024)
    fail(GRASPD_ERR_INVALID_ARGUMENT, "resolution must be in [2, 1024], got ", resolution);
  if (!(padding >= 0) || !std::isfinite(padding))
    fail(GRASPD_ERR_INVALID_ARGUMENT, "padding must be finite and >= 0, got ", padding);
  if (mesh.faces.size() >= (1ull << 31)) fail(GRASPD_ERR_INVALID_ARGUMENT, "mesh has too many faces");

  SdfGrid g;
  mesh.bounds(g.bbox_min, g.bbox_max);
  g.num_vertices = int64_t(mesh.vertices.size());
  g.num_faces = int64_t(mesh.faces.size());
  const Vec3 extent = (g.bbox_max - g.bbox_min) + Vec3::Constant(2 * padding);
  g.h = extent.maxCoeff() / double(resolution);
  const Vec3 center = 0.5 * (g.bbox_min + g.bbox_max);
  for (int k = 0; k < 3; ++k) {
    g.dims[k] = std::max<int64_t>(2, int64_t(std::ceil(extent[k] / g.h - 1e-9)) + 1);
    g.origin[k] = center[k] - 0.5 * g.h * double(g.dims[k] - 1);
  }
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const int64_t N = nx * ny * nz;
  const int64_t nf = int64_t(mesh.faces.size());
  const int nt = num_threads();
  const auto& V = mesh.vertices;
  const auto& F = mesh.faces;

  // ---- 1. narrow band -------------------------------------------------------
  std::vector<std::atomic<uint64_t>> band(N);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (int64_t i = 0; i < N; ++i) band[i].store(kEmpty, std::memory_order_relaxed);
  const double band_dist = kBand * g.h;
#pragma omp parallel for num_threads(nt) schedule(dynamic, 64)
  for (int64_t t = 0; t < nf; ++t) {
    const Vec3 &a = V[F[t][0]], &b = V[F[t][1]], &c = V[F[t][2]];
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    int64_t i0[3], i1[3];
    for (int k = 0; k < 3; ++k) {
      i0[k] = std::max<int64_t>(0, int64_t(std::floor((lo[k] - g.origin[k]) / g.h)) - kBand);
      i1[k] = std::min<int64_t>(g.dims[k] - 1, int64_t(std::ceil((hi[k] - g.origin[k]) / g.h)) + kBand);
    }
    for (int64_t k = i0[2]; k <= i1[2]; ++k)
      for (int64_t j = i0[1]; j <= i1[1]; ++j)
        for (int64_t i = i0[0]; i <= i1[0]; ++i) {
          const double d2 = closest_point_triangle(g.node(i, j, k), a, b, c);
          if (d2 <= band_dist * band_dist)
            atomic_min(band[g.index(i, j, k)], pack(float(std::sqrt(d2)), uint32_t(t)));
        }
  }

  // ---- 2. feature transform to the nearest band node ------------------------
  constexpr int32_t kInf = std::numeric_limits<int32_t>::max();
  std::vector<int32_t> D(N), Fe(N), D2(N), Fe2(N);
  bool any_seed = false;
#pragma omp parallel for num_threads(nt) schedule(static) reduction(|| : any_seed)
  for (int64_t i = 0; i < N; ++i) {
    const bool seed = band[i].load(std::memory_order_relaxed) != kEmpty;
    D[i] = seed ? 0 : kInf;
    Fe[i] = seed ? int32_t(i) : -1;
    any_seed = any_seed || seed;
  }
  if (!any_seed) fail(GRASPD_ERR_INTERNAL, "no grid node lies near the mesh surface");
  // Pass along each axis in turn: lines of `len` nodes with `stride`, enumerated
  // by the two other axes.
  auto pass = [&](int axis, std::vector<int32_t>& fin, std::vector<int32_t>& featin,
                  std::vector<int32_t>& fout, std::vector<int32_t>& featout) {
    const int64_t len = g.dims[axis];
    const int64_t stride = axis == 0 ? 1 : (axis == 1 ? nx : nx * ny);
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    const int64_t nb = g.dims[b], nc = g.dims[c];
    const int64_t sb = b == 0 ? 1 : (b == 1 ? nx : nx * ny);
    const int64_t sc = c == 0 ? 1 : (c == 1 ? nx : nx * ny);
    // Per-thread scratch, allocated before the region (no allocation may throw inside it).
    std::vector<std::vector<int32_t>> scratch(4 * nt, std::vector<int32_t>(len));
    std::vector<std::vector<int64_t>> vs(nt, std::vector<int64_t>(len));
    std::vector<std::vector<double>> zs(nt, std::vector<double>(len + 1));
#pragma omp parallel num_threads(nt)
    {
#ifdef _OPENMP
      const int tid = omp_get_thread_num();
#else
      const int tid = 0;
#endif
      std::vector<int32_t>&lf = scratch[4 * tid], &lfe = scratch[4 * tid + 1], &of = scratch[4 * tid + 2],
                             &ofe = scratch[4 * tid + 3];
      std::vector<int64_t>& v = vs[tid];
      std::vector<double>& z = zs[tid];
#pragma omp for schedule(static)
      for (int64_t line = 0; line < nb * nc; ++line) {
        const int64_t start = (line % nb) * sb + (line / nb) * sc;
        for (int64_t q = 0; q < len; ++q) {
          lf[q] = fin[start + q * stride];
          lfe[q] = featin[start + q * stride];
        }
        dt1d(lf.data(), lfe.data(), len, of.data(), ofe.data(), v, z);
        for (int64_t q = 0; q < len; ++q) {
          fout[start + q * stride] = of[q];
          featout[start + q * stride] = ofe[q];
        }
      }
    }
  };
  pass(0, D, Fe, D2, Fe2);
  pass(1, D2, Fe2, D, Fe);
  pass(2, D, Fe, D2, Fe2);
  // Fe2 now holds the nearest band node of every node; D, Fe, D2 are free.
  std::vector<int32_t>().swap(D);
  std::vector<int32_t>().swap(D2);
  std::vector<int32_t>& tri_of = Fe;  // reuse: closest triangle id per node
  g.values.assign(N, 0.f);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i) {
        const int64_t id = g.index(i, j, k);
        const uint32_t t = uint32_t(band[Fe2[id]].load(std::memory_order_relaxed) & 0xffffffffu);
        tri_of[id] = int32_t(t);
        g.values[id] = float(std::sqrt(closest_point_triangle(g.node(i, j, k), V[F[t][0]], V[F[t][1]], V[F[t][2]])));
      }
  std::vector<std::atomic<uint64_t>>().swap(band);
  std::vector<int32_t>().swap(Fe2);

  // ---- 3. sign by ray-parity votes -------------------------------------------
  // vote(faces): the votes of the lines through every node, from the triangles listed (all
  // when faces is empty); the share of odd lines goes to g.unreliable_line_fraction.
  std::vector<uint8_t> votes_in(N, 0), votes(N, 0);
  auto vote = [&](const std::vector<int64_t>& faces) {
    std::fill(votes_in.begin(), votes_in.end(), uint8_t(0));
    std::fill(votes.begin(), votes.end(), uint8_t(0));
    const int64_t nsf = faces.empty() ? nf : int64_t(faces.size());
    int64_t lines_total = 0, lines_odd = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const int b = (axis + 1) % 3, c = (axis + 2) % 3;
      const int64_t nb = g.dims[b], nc = g.dims[c], len = g.dims[axis];
      const int64_t stride = axis == 0 ? 1 : (axis == 1 ? nx : nx * ny);
      const int64_t sb = b == 0 ? 1 : (b == 1 ? nx : nx * ny);
      const int64_t sc = c == 0 ? 1 : (c == 1 ? nx : nx * ny);
      const int64_t nlines = nb * nc;
      std::vector<std::vector<Crossing>> local(nt);
      bool oom = false;
#pragma omp parallel num_threads(nt) reduction(|| : oom)
      {
#ifdef _OPENMP
        auto& out = local[omp_get_thread_num()];
#else
        auto& out = local[0];
#endif
#pragma omp for schedule(dynamic, 256)
        for (int64_t st = 0; st < nsf; ++st) {
          const int64_t t = faces.empty() ? st : faces[size_t(st)];
          double P[3][3];
          for (int m = 0; m < 3; ++m)
            for (int k = 0; k < 3; ++k) P[m][k] = (V[F[t][m]][k] - g.origin[k]) / g.h;
          const double lob = std::min({P[0][b], P[1][b], P[2][b]}), hib = std::max({P[0][b], P[1][b], P[2][b]});
          const double loc = std::min({P[0][c], P[1][c], P[2][c]}), hic = std::max({P[0][c], P[1][c], P[2][c]});
          const int64_t jb0 = std::max<int64_t>(0, int64_t(std::ceil(lob))), jb1 = std::min<int64_t>(nb - 1, int64_t(std::floor(hib)));
          const int64_t jc0 = std::max<int64_t>(0, int64_t(std::ceil(loc))), jc1 = std::min<int64_t>(nc - 1, int64_t(std::floor(hic)));
          for (int64_t jc = jc0; jc <= jc1; ++jc)
            for (int64_t jb = jb0; jb <= jb1; ++jb) {
              const double px = double(jb), py = double(jc);
              const int s0 = edge_sign(P[1][b], P[1][c], P[2][b], P[2][c], px, py);
              const int s1 = edge_sign(P[2][b], P[2][c], P[0][b], P[0][c], px, py);
              const int s2 = edge_sign(P[0][b], P[0][c], P[1][b], P[1][c], px, py);
              if (!(s0 == s1 && s1 == s2)) continue;
              const double e0 = edge_value(P[1][b], P[1][c], P[2][b], P[2][c], px, py);
              const double e1 = edge_value(P[2][b], P[2][c], P[0][b], P[0][c], px, py);
              const double e2 = edge_value(P[0][b], P[0][c], P[1][b], P[1][c], px, py);
              const double sum = e0 + e1 + e2;
              double s;
              if (sum != 0) s = (e0 * P[0][axis] + e1 * P[1][axis] + e2 * P[2][axis]) / sum;
              else s = (P[0][axis] + P[1][axis] + P[2][axis]) / 3.0;
              try {
                out.push_back(Crossing{jb + nb * jc, float(s)});
              } catch (...) {  // out of memory: reported after the region
                oom = true;
              }
            }
        }
      }
      if (oom) throw std::bad_alloc();
      // Counting sort of the crossings by line.
      std::vector<int64_t> start(nlines + 1, 0);
      for (auto& l : local)
        for (auto& x : l) ++start[x.line + 1];
      for (int64_t i = 0; i < nlines; ++i) start[i + 1] += start[i];
      std::vector<float> svals(start[nlines]);
      {
        std::vector<int64_t> fill(start.begin(), start.end() - 1);
        for (auto& l : local)
          for (auto& x : l) svals[fill[x.line]++] = x.s;
      }
      local.clear();
      int64_t odd = 0, total = 0;
#pragma omp parallel for num_threads(nt) schedule(dynamic, 64) reduction(+ : odd, total)
      for (int64_t line = 0; line < nlines; ++line) {
        const int64_t s0 = start[line], s1 = start[line + 1];
        if (s1 > s0) ++total;
        const int64_t base = (line % nb) * sb + (line / nb) * sc;
        if ((s1 - s0) % 2 == 1) {
          ++odd;
          continue;
        }
        std::sort(svals.begin() + s0, svals.begin() + s1);
        int64_t next = s0;
        int parity = 0;
        for (int64_t q = 0; q < len; ++q) {
          while (next < s1 && double(svals[next]) < double(q)) {
            parity ^= 1;
            ++next;
          }
          const int64_t id = base + q * stride;
          votes[id] += 1;
          votes_in[id] += uint8_t(parity);
        }
      }
      lines_total += total;
      lines_odd += odd;
    }
    g.unreliable_line_fraction = lines_total ? double(lines_odd) / double(lines_total) : 0.0;
  };
  // inside_flags(): whether each node is inside by its votes (a tie or no vote: the side of
  // its closest triangle's face); returns how many are.
  std::vector<uint8_t> is_in(N, 0);
  auto inside_flags = [&]() {
    int64_t inside = 0;
#pragma omp parallel for num_threads(nt) schedule(static) reduction(+ : inside)
    for (int64_t k = 0; k < nz; ++k)
      for (int64_t j = 0; j < ny; ++j)
        for (int64_t i = 0; i < nx; ++i) {
          const int64_t id = g.index(i, j, k);
          bool in;
          if (2 * votes_in[id] > votes[id]) in = true;
          else if (2 * votes_in[id] < votes[id]) in = false;
          else {  // no reliable vote or a tie: side of the closest triangle's face
            const auto& f = F[tri_of[id]];
            const Vec3 p = g.node(i, j, k);
            Vec3 q;
            closest_point_triangle(p, V[f[0]], V[f[1]], V[f[2]], &q);
            const Vec3 n = (V[f[1]] - V[f[0]]).cross(V[f[2]] - V[f[0]]);
            in = (p - q).dot(n) < 0;
          }
          is_in[id] = uint8_t(in);
          inside += in;
        }
    return inside;
  };
  vote({});
  int64_t inside = inside_flags();
  if (inside == 0 || g.unreliable_line_fraction > 0.5) {
    // A mesh the sign would refuse may be a shell written twice (every triangle repeated, as
    // exporters that write per-face attributes can leave it): each line crosses it an even
    // number of times and nothing is inside. Counted once, each distinct triangle (the same
    // three corner positions in any order) decides again. Only such meshes take this path:
    // two closed parts that share a face are right as they are and stay so.
    const std::vector<int64_t> distinct = distinct_triangles(V, F);
    if (int64_t(distinct.size()) < nf) {
      vote(distinct);
      inside = inside_flags();
    }
  }
#pragma omp parallel for num_threads(nt) schedule(static)
  for (int64_t id = 0; id < N; ++id)
    if (is_in[id]) g.values[id] = -g.values[id];
  if (inside == 0)
    fail(GRASPD_ERR_INVALID_MESH,
         "object mesh encloses no volume at this grid resolution (is it an open surface, or "
         "thinner than one cell of ", g.h, " m?)");
  if (g.unreliable_line_fraction > 0.5)
    fail(GRASPD_ERR_INVALID_MESH, "object mesh is not closed: ",
         int(100 * g.unreliable_line_fraction), "% of sign rays cross it an odd number of times");
  return g;
}

}  // namespace graspd
