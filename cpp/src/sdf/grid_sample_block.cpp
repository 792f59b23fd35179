#include "sdf/grid_sample_block.hpp"

#include <algorithm>
#include <cstring>

#include "common/cpu_features.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define GRASPD_HAVE_AVX2_PATH 1
#endif

namespace graspd {
namespace {

void block_scalar(const SdfGrid& g, int begin, int n, const double* x, const double* y, const double* z,
                  double* phi, double* gx, double* gy, double* gz, const SdfBlockHessian* H) {
  for (int i = begin; i < n; ++i) {
    const SdfSample s = sdf_sample<true>(g, Vec3(x[i], y[i], z[i]));
    phi[i] = s.phi;
    gx[i] = s.grad.x();
    gy[i] = s.grad.y();
    gz[i] = s.grad.z();
    if (H) {
      H->txy[i] = s.txy;
      H->txz[i] = s.txz;
      H->tyz[i] = s.tyz;
      H->ex[i] = s.e.x();
      H->ey[i] = s.e.y();
      H->ez[i] = s.e.z();
      H->dist[i] = s.dist;
      H->in[i] = (s.in[0] ? 1 : 0) | (s.in[1] ? 2 : 0) | (s.in[2] ? 4 : 0);
    }
  }
}

#ifdef GRASPD_HAVE_AVX2_PATH
#define GRASPD_AVX2 __attribute__((target("avx2"), always_inline)) inline
GRASPD_AVX2 __m256d lerp(__m256d a, __m256d b, __m256d s) {
  return _mm256_add_pd(a, _mm256_mul_pd(s, _mm256_sub_pd(b, a)));  // a + s (b - a), as the scalar code
}
// A cell's eight corners as eight floats: the x-pairs at (y, z) offsets 0, sy, sz, sy + sz,
// each one 64-bit load (no gather instruction: gathers are microcoded and slower on several
// x86 cores, measured here 1.5x for the whole sampler).
GRASPD_AVX2 __m256 corner_row(const float* src, int sy, int sz) {
  const __m128i lo = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(src)),
                                        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + sy)));
  const __m128i hi = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + sz)),
                                        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + sy + sz)));
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_castsi128_ps(lo)), _mm_castsi128_ps(hi), 1);
}

// What the first pass of block_avx2 leaves for the second, per group of four points.
struct CellGroup {
  __m256d t[3], e[3], inm[3];  // cell coordinates, clamp offsets, in-grid masks
  __m256d dist, inv;           // |e| and 1 / |e| (set when not all_in)
  alignas(16) int idx[4];      // node index of each cell's first corner
  int m[3];                    // movemasks of inm
  bool all_in;
};
constexpr int kCellGroups = 16;  // 64 points a pass

// Only AVX2 (no FMA) so the compiler cannot contract a * b + c: results stay bitwise equal
// to the scalar path. Two passes over up to 64 points: first every point's cell, clamp
// offsets and distance (and a prefetch of its corners), then the corner reads and the
// interpolation. Each pass is a loop of short independent iterations, so the CPU overlaps
// the grid reads and the square roots of many points; one long iteration per point group
// would expose their latencies (measured: 1.6x for the whole sampler).
__attribute__((target("avx2"))) void block_avx2(const SdfGrid& g, int n, const double* x, const double* y,
                                                const double* z, double* phi, double* gx, double* gy,
                                                double* gz, const SdfBlockHessian* H, SdfCornerCache* cache) {
  const __m256d inv_h2 = _mm256_set1_pd((1.0 / g.h) * (1.0 / g.h));
  const double inv_h_s = 1.0 / g.h;
  const __m256d inv_h = _mm256_set1_pd(inv_h_s), h = _mm256_set1_pd(g.h), zero = _mm256_setzero_pd();
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d o[3] = {_mm256_set1_pd(g.origin[0]), _mm256_set1_pd(g.origin[1]), _mm256_set1_pd(g.origin[2])};
  const __m256d umax[3] = {_mm256_set1_pd(double(g.dims[0] - 1)), _mm256_set1_pd(double(g.dims[1] - 1)),
                           _mm256_set1_pd(double(g.dims[2] - 1))};
  const __m256d cmax[3] = {_mm256_set1_pd(double(g.dims[0] - 2)), _mm256_set1_pd(double(g.dims[1] - 2)),
                           _mm256_set1_pd(double(g.dims[2] - 2))};
  const __m256d nx = _mm256_set1_pd(double(g.dims[0])), ny = _mm256_set1_pd(double(g.dims[1]));
  const int sy = int(g.dims[0]), sz = int(g.dims[0] * g.dims[1]);
  const float* V = g.values.data();
  const double* P[3] = {x, y, z};
  CellGroup grp[kCellGroups];
  int i = 0;
  while (i + 4 <= n) {
    const int ng = std::min(kCellGroups, (n - i) / 4);
    // Pass 1: cells.
    for (int q = 0; q < ng; ++q) {
      CellGroup& G = grp[q];
      const int iq = i + 4 * q;
      __m256d c[3], dist2 = zero;
      for (int k = 0; k < 3; ++k) {
        const __m256d p = _mm256_loadu_pd(P[k] + iq);
        const __m256d u = _mm256_mul_pd(_mm256_sub_pd(p, o[k]), inv_h);
        // uc = !(u > 0) ? 0 : (u > umax ? umax : u), as in sdf_sample: max_pd gives its second
        // operand (+0) for a NaN and for u = -0; uc == u exactly where u is in range.
        const __m256d uc = _mm256_min_pd(_mm256_max_pd(u, zero), umax[k]);
        G.inm[k] = _mm256_cmp_pd(uc, u, _CMP_EQ_OQ);
        G.m[k] = _mm256_movemask_pd(G.inm[k]);
        const __m256d ek = _mm256_sub_pd(p, _mm256_add_pd(o[k], _mm256_mul_pd(uc, h)));
        G.e[k] = _mm256_andnot_pd(G.inm[k], ek);
        dist2 = _mm256_add_pd(dist2, _mm256_mul_pd(G.e[k], G.e[k]));
        const __m256d ci = _mm256_min_pd(_mm256_round_pd(uc, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC), cmax[k]);
        c[k] = ci;
        G.t[k] = _mm256_sub_pd(uc, ci);
      }
      G.all_in = (G.m[0] & G.m[1] & G.m[2]) == 15;  // the common case: e = 0, nothing to add
      if (!G.all_in) {
        G.dist = _mm256_sqrt_pd(dist2);
        G.inv = _mm256_div_pd(one, G.dist);
      }
      // Node index (exact in double: < 2^31).
      const __m256d idxd = _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(c[2], ny), c[1]), nx), c[0]);
      _mm_store_si128(reinterpret_cast<__m128i*>(G.idx), _mm256_cvttpd_epi32(idxd));
      for (int k = 0; k < 4; ++k) {  // the corners' cache lines, for pass 2
        if (cache && cache->cell[iq + k] == G.idx[k]) continue;
        const float* src = V + G.idx[k];
        _mm_prefetch(reinterpret_cast<const char*>(src), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(src + sy), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(src + sz), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(src + sy + sz), _MM_HINT_T0);
      }
    }
    // Pass 2: corners and interpolation.
    for (int q = 0; q < ng; ++q, i += 4) {
      const CellGroup& G = grp[q];
      const int* idx = G.idx;
      // Each point's eight corners as one row of eight floats (x fastest: the pairs at
      // (y, z) = (0, 0), (1, 0), (0, 1), (1, 1)), from the cache or from the grid: a pair of
      // x-neighbours is one 64-bit load. The four rows are then transposed into corner lanes.
      __m256 r[4];
      if (cache) {  // the points' last cells: copy the corners of those that moved, read all from the cache
        for (int k = 0; k < 4; ++k) {
          if (cache->cell[i + k] == idx[k]) continue;
          cache->cell[i + k] = idx[k];
          float* dst = cache->corners + 8 * size_t(i + k);
          const float* src = V + idx[k];
          std::memcpy(dst, src, 2 * sizeof(float));
          std::memcpy(dst + 2, src + sy, 2 * sizeof(float));
          std::memcpy(dst + 4, src + sz, 2 * sizeof(float));
          std::memcpy(dst + 6, src + sy + sz, 2 * sizeof(float));
        }
        const float* C = cache->corners + 8 * size_t(i);
        for (int k = 0; k < 4; ++k) r[k] = _mm256_loadu_ps(C + 8 * k);
      } else {
        for (int k = 0; k < 4; ++k) r[k] = corner_row(V + idx[k], sy, sz);
      }
      __m256d c000, c100, c010, c110, c001, c101, c011, c111;
      {  // four points x eight corners, transposed to eight corners x four points
        const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
        const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
        const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
        const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
        c000 = _mm256_cvtps_pd(_mm256_castps256_ps128(u0)), c001 = _mm256_cvtps_pd(_mm256_extractf128_ps(u0, 1));
        c100 = _mm256_cvtps_pd(_mm256_castps256_ps128(u1)), c101 = _mm256_cvtps_pd(_mm256_extractf128_ps(u1, 1));
        c010 = _mm256_cvtps_pd(_mm256_castps256_ps128(u2)), c011 = _mm256_cvtps_pd(_mm256_extractf128_ps(u2, 1));
        c110 = _mm256_cvtps_pd(_mm256_castps256_ps128(u3)), c111 = _mm256_cvtps_pd(_mm256_extractf128_ps(u3, 1));
      }
      const __m256d tx = G.t[0], ty = G.t[1], tz = G.t[2];
      const __m256d c00 = lerp(c000, c100, tx), c10 = lerp(c010, c110, tx);
      const __m256d c01 = lerp(c001, c101, tx), c11 = lerp(c011, c111, tx);
      const __m256d c0 = lerp(c00, c10, ty), c1 = lerp(c01, c11, ty);
      __m256d T = lerp(c0, c1, tz);
      const __m256d ax0 = _mm256_sub_pd(c100, c000), ax1 = _mm256_sub_pd(c110, c010);
      const __m256d ax2 = _mm256_sub_pd(c101, c001), ax3 = _mm256_sub_pd(c111, c011);
      const __m256d dx0 = lerp(ax0, ax1, ty), dx1 = lerp(ax2, ax3, ty);
      const __m256d Tx = lerp(dx0, dx1, tz);
      const __m256d d10 = _mm256_sub_pd(c10, c00), d11 = _mm256_sub_pd(c11, c01);
      const __m256d Ty = lerp(d10, d11, tz);
      const __m256d Tz = _mm256_sub_pd(c1, c0);
      __m256d Gr[3] = {_mm256_and_pd(G.inm[0], _mm256_mul_pd(Tx, inv_h)),
                       _mm256_and_pd(G.inm[1], _mm256_mul_pd(Ty, inv_h)),
                       _mm256_and_pd(G.inm[2], _mm256_mul_pd(Tz, inv_h))};
      __m256d dist = zero;
      if (!G.all_in) {
        dist = G.dist;
        // added only where outside (a lane inside keeps its values, the sign of a zero too)
        const __m256d outside = _mm256_cmp_pd(dist, zero, _CMP_GT_OQ);
        T = _mm256_blendv_pd(T, _mm256_add_pd(T, dist), outside);
        for (int k = 0; k < 3; ++k)
          Gr[k] = _mm256_blendv_pd(Gr[k], _mm256_add_pd(Gr[k], _mm256_mul_pd(G.e[k], G.inv)), outside);
      }
      _mm256_storeu_pd(phi + i, T);
      _mm256_storeu_pd(gx + i, Gr[0]);
      _mm256_storeu_pd(gy + i, Gr[1]);
      _mm256_storeu_pd(gz + i, Gr[2]);
      if (H) {  // as sdf_sample<true>: (mixed derivative in cell units) * inv_h^2
        const __m256d txy = _mm256_add_pd(
            _mm256_sub_pd(ax1, ax0), _mm256_mul_pd(tz, _mm256_sub_pd(_mm256_sub_pd(ax3, ax2), _mm256_sub_pd(ax1, ax0))));
        _mm256_storeu_pd(H->txy + i, _mm256_mul_pd(txy, inv_h2));
        _mm256_storeu_pd(H->txz + i, _mm256_mul_pd(_mm256_sub_pd(dx1, dx0), inv_h2));
        _mm256_storeu_pd(H->tyz + i, _mm256_mul_pd(_mm256_sub_pd(d11, d10), inv_h2));
        if (!G.all_in) {  // (left unwritten where the four are inside, see SdfBlockHessian)
          _mm256_storeu_pd(H->ex + i, G.e[0]);
          _mm256_storeu_pd(H->ey + i, G.e[1]);
          _mm256_storeu_pd(H->ez + i, G.e[2]);
          _mm256_storeu_pd(H->dist + i, dist);
        }
        for (int k = 0; k < 4; ++k)
          H->in[i + k] = (unsigned char)(((G.m[0] >> k) & 1) | (((G.m[1] >> k) & 1) << 1) | (((G.m[2] >> k) & 1) << 2));
      }
    }
  }
  block_scalar(g, i, n, x, y, z, phi, gx, gy, gz, H);
}
#endif

}  // namespace

bool sdf_sample_block_uses_avx2() { return cpu_has_avx2(); }

void sdf_sample_block(const SdfGrid& g, int n, const double* x, const double* y, const double* z, double* phi,
                      double* gx, double* gy, double* gz, const SdfBlockHessian* hess, SdfCornerCache* cache) {
#ifdef GRASPD_HAVE_AVX2_PATH
  // The lanes index nodes with 32-bit integers: grids of 2^31 nodes or more go scalar.
  const int64_t last = g.dims[0] * g.dims[1] * g.dims[2] + g.dims[0] * g.dims[1] + g.dims[0] + 1;
  if (sdf_sample_block_uses_avx2() && last < (int64_t(1) << 31)) {
    block_avx2(g, n, x, y, z, phi, gx, gy, gz, hess, cache);
    return;
  }
#endif
  block_scalar(g, 0, n, x, y, z, phi, gx, gy, gz, hess);
}

}  // namespace graspd
