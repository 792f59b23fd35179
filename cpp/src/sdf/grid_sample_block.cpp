#include "sdf/grid_sample_block.hpp"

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
// Four scalar loads rather than a gather instruction: gathers are microcoded and slower on
// several x86 cores (measured here: 1.5x for the whole sampler).
GRASPD_AVX2 __m256d corner(const float* V, const int* idx, int off) {
  return _mm256_set_pd(V[idx[3] + off], V[idx[2] + off], V[idx[1] + off], V[idx[0] + off]);
}

// Only AVX2 (no FMA) so the compiler cannot contract a * b + c: results stay bitwise equal
// to the scalar path.
__attribute__((target("avx2"))) void block_avx2(const SdfGrid& g, int n, const double* x, const double* y,
                                                const double* z, double* phi, double* gx, double* gy,
                                                double* gz, const SdfBlockHessian* H, SdfCornerCache* cache) {
  const __m256d inv_h2 = _mm256_set1_pd((1.0 / g.h) * (1.0 / g.h));
  const double inv_h_s = 1.0 / g.h;
  const __m256d inv_h = _mm256_set1_pd(inv_h_s), h = _mm256_set1_pd(g.h), zero = _mm256_setzero_pd();
  const __m256d o[3] = {_mm256_set1_pd(g.origin[0]), _mm256_set1_pd(g.origin[1]), _mm256_set1_pd(g.origin[2])};
  const __m256d umax[3] = {_mm256_set1_pd(double(g.dims[0] - 1)), _mm256_set1_pd(double(g.dims[1] - 1)),
                           _mm256_set1_pd(double(g.dims[2] - 1))};
  const __m256d cmax[3] = {_mm256_set1_pd(double(g.dims[0] - 2)), _mm256_set1_pd(double(g.dims[1] - 2)),
                           _mm256_set1_pd(double(g.dims[2] - 2))};
  const __m256d nx = _mm256_set1_pd(double(g.dims[0])), ny = _mm256_set1_pd(double(g.dims[1]));
  const int sx = 1, sy = int(g.dims[0]), sz = int(g.dims[0] * g.dims[1]);
  const float* V = g.values.data();
  const double* P[3] = {x, y, z};
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    __m256d t[3], e[3], c[3], inm[3];
    __m256d dist2 = zero;
    for (int k = 0; k < 3; ++k) {
      const __m256d p = _mm256_loadu_pd(P[k] + i);
      const __m256d u = _mm256_mul_pd(_mm256_sub_pd(p, o[k]), inv_h);
      // uc = !(u >= 0) ? 0 : (u > umax ? umax : u)   (a NaN clamps to 0, as in sdf_sample)
      __m256d uc = _mm256_blendv_pd(u, umax[k], _mm256_cmp_pd(u, umax[k], _CMP_GT_OQ));
      uc = _mm256_blendv_pd(uc, zero, _mm256_cmp_pd(u, zero, _CMP_NGE_UQ));
      inm[k] = _mm256_and_pd(_mm256_cmp_pd(u, zero, _CMP_GE_OQ), _mm256_cmp_pd(u, umax[k], _CMP_LE_OQ));
      const __m256d ek = _mm256_sub_pd(p, _mm256_add_pd(o[k], _mm256_mul_pd(uc, h)));
      e[k] = _mm256_blendv_pd(ek, zero, inm[k]);
      dist2 = _mm256_add_pd(dist2, _mm256_mul_pd(e[k], e[k]));
      __m256d ci = _mm256_round_pd(uc, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
      ci = _mm256_blendv_pd(ci, cmax[k], _mm256_cmp_pd(ci, cmax[k], _CMP_GT_OQ));
      c[k] = ci;
      t[k] = _mm256_sub_pd(uc, ci);
    }
    // Node index (exact in double: < 2^31), then the 8 corners (scalar loads, or the cache).
    const __m256d idxd = _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(c[2], ny), c[1]), nx), c[0]);
    alignas(16) int idx[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(idx), _mm256_cvttpd_epi32(idxd));
    __m256d c000, c100, c010, c110, c001, c101, c011, c111;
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
      // four points x eight corners, transposed to eight corners x four points
      const float* C = cache->corners + 8 * size_t(i);
      const __m256 r0 = _mm256_loadu_ps(C), r1 = _mm256_loadu_ps(C + 8), r2 = _mm256_loadu_ps(C + 16),
                   r3 = _mm256_loadu_ps(C + 24);
      const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
      const __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
      const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
      const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
      c000 = _mm256_cvtps_pd(_mm256_castps256_ps128(u0)), c001 = _mm256_cvtps_pd(_mm256_extractf128_ps(u0, 1));
      c100 = _mm256_cvtps_pd(_mm256_castps256_ps128(u1)), c101 = _mm256_cvtps_pd(_mm256_extractf128_ps(u1, 1));
      c010 = _mm256_cvtps_pd(_mm256_castps256_ps128(u2)), c011 = _mm256_cvtps_pd(_mm256_extractf128_ps(u2, 1));
      c110 = _mm256_cvtps_pd(_mm256_castps256_ps128(u3)), c111 = _mm256_cvtps_pd(_mm256_extractf128_ps(u3, 1));
    } else {
      c000 = corner(V, idx, 0), c100 = corner(V, idx, sx), c010 = corner(V, idx, sy);
      c110 = corner(V, idx, sx + sy), c001 = corner(V, idx, sz), c101 = corner(V, idx, sx + sz);
      c011 = corner(V, idx, sy + sz), c111 = corner(V, idx, sx + sy + sz);
    }
    const __m256d tx = t[0], ty = t[1], tz = t[2];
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
    __m256d G[3] = {_mm256_and_pd(inm[0], _mm256_mul_pd(Tx, inv_h)), _mm256_and_pd(inm[1], _mm256_mul_pd(Ty, inv_h)),
                    _mm256_and_pd(inm[2], _mm256_mul_pd(Tz, inv_h))};
    const int m0 = _mm256_movemask_pd(inm[0]), m1 = _mm256_movemask_pd(inm[1]), m2 = _mm256_movemask_pd(inm[2]);
    const bool all_in = (m0 & m1 & m2) == 15;  // the common case: e = 0, nothing to add
    __m256d dist = zero;
    if (!all_in) {
      dist = _mm256_sqrt_pd(dist2);
      const __m256d outside = _mm256_cmp_pd(dist, zero, _CMP_GT_OQ);
      const __m256d inv = _mm256_div_pd(_mm256_set1_pd(1.0), dist);
      T = _mm256_add_pd(T, _mm256_and_pd(outside, dist));
      for (int k = 0; k < 3; ++k) G[k] = _mm256_add_pd(G[k], _mm256_and_pd(outside, _mm256_mul_pd(e[k], inv)));
    }
    _mm256_storeu_pd(phi + i, T);
    _mm256_storeu_pd(gx + i, G[0]);
    _mm256_storeu_pd(gy + i, G[1]);
    _mm256_storeu_pd(gz + i, G[2]);
    if (H) {  // as sdf_sample<true>: (mixed derivative in cell units) * inv_h^2
      const __m256d txy = _mm256_add_pd(_mm256_sub_pd(ax1, ax0),
                                        _mm256_mul_pd(tz, _mm256_sub_pd(_mm256_sub_pd(ax3, ax2), _mm256_sub_pd(ax1, ax0))));
      _mm256_storeu_pd(H->txy + i, _mm256_mul_pd(txy, inv_h2));
      _mm256_storeu_pd(H->txz + i, _mm256_mul_pd(_mm256_sub_pd(dx1, dx0), inv_h2));
      _mm256_storeu_pd(H->tyz + i, _mm256_mul_pd(_mm256_sub_pd(d11, d10), inv_h2));
      if (!all_in) {  // (left unwritten where the four are inside, see SdfBlockHessian)
        _mm256_storeu_pd(H->ex + i, e[0]);
        _mm256_storeu_pd(H->ey + i, e[1]);
        _mm256_storeu_pd(H->ez + i, e[2]);
        _mm256_storeu_pd(H->dist + i, dist);
      }
      for (int k = 0; k < 4; ++k)
        H->in[i + k] = (unsigned char)(((m0 >> k) & 1) | (((m1 >> k) & 1) << 1) | (((m2 >> k) & 1) << 2));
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
