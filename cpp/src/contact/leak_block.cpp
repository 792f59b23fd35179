#include "contact/leak_block.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define GRASPD_HAVE_AVX2_PATH 1
#endif

namespace graspd {
namespace {

void leak_scalar(int begin, int n, const double* x, const double* y, const double* z, const double* phi,
                 const double* gx, const double* gy, const double* gz, double r, double leak, const double* adj_f,
                 const Vec3& aF, const Vec3& aT, Vec3& F, Vec3& M) {
  for (int j = begin; j < n; ++j) {
    if (!(phi[j] - r >= 0)) continue;
    const Vec3 p(x[j], y[j], z[j]), gr(gx[j], gy[j], gz[j]);
    const double ng = gr.norm();
    if (!(ng > 1e-12)) continue;
    Vec3 gf = adj_f ? load3(adj_f + 3 * j) : Vec3::Zero();
    gf += aF + aT.cross(p);
    const Vec3 g = (leak * gf.dot(gr * (1.0 / ng))) * gr;
    F += g;
    M += p.cross(g);
  }
}

#ifdef GRASPD_HAVE_AVX2_PATH
__attribute__((target("avx2"))) void leak_avx2(int n, const double* x, const double* y, const double* z,
                                               const double* phi, const double* gx, const double* gy,
                                               const double* gz, double r, double leak, const double* adj_f,
                                               const Vec3& aF, const Vec3& aT, Vec3& F, Vec3& M) {
  const __m256d rr = _mm256_set1_pd(r), lk = _mm256_set1_pd(leak), tiny = _mm256_set1_pd(1e-12);
  const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  const __m256d aFx = _mm256_set1_pd(aF.x()), aFy = _mm256_set1_pd(aF.y()), aFz = _mm256_set1_pd(aF.z());
  const __m256d aTx = _mm256_set1_pd(aT.x()), aTy = _mm256_set1_pd(aT.y()), aTz = _mm256_set1_pd(aT.z());
  __m256d Fx = zero, Fy = zero, Fz = zero, Mx = zero, My = zero, Mz = zero;
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const __m256d X = _mm256_loadu_pd(x + j), Y = _mm256_loadu_pd(y + j), Z = _mm256_loadu_pd(z + j);
    const __m256d Gx = _mm256_loadu_pd(gx + j), Gy = _mm256_loadu_pd(gy + j), Gz = _mm256_loadu_pd(gz + j);
    const __m256d ng = _mm256_sqrt_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(Gx, Gx), _mm256_mul_pd(Gy, Gy)),
                                                    _mm256_mul_pd(Gz, Gz)));
    const __m256d mask = _mm256_and_pd(_mm256_cmp_pd(_mm256_sub_pd(_mm256_loadu_pd(phi + j), rr), zero, _CMP_GE_OQ),
                                       _mm256_cmp_pd(ng, tiny, _CMP_GT_OQ));
    if (_mm256_movemask_pd(mask) == 0) continue;
    __m256d gfx = _mm256_add_pd(aFx, _mm256_sub_pd(_mm256_mul_pd(aTy, Z), _mm256_mul_pd(aTz, Y)));
    __m256d gfy = _mm256_add_pd(aFy, _mm256_sub_pd(_mm256_mul_pd(aTz, X), _mm256_mul_pd(aTx, Z)));
    __m256d gfz = _mm256_add_pd(aFz, _mm256_sub_pd(_mm256_mul_pd(aTx, Y), _mm256_mul_pd(aTy, X)));
    if (adj_f) {
      const double* a = adj_f + 3 * j;
      gfx = _mm256_add_pd(_mm256_set_pd(a[9], a[6], a[3], a[0]), gfx);
      gfy = _mm256_add_pd(_mm256_set_pd(a[10], a[7], a[4], a[1]), gfy);
      gfz = _mm256_add_pd(_mm256_set_pd(a[11], a[8], a[5], a[2]), gfz);
    }
    const __m256d inv = _mm256_div_pd(one, ng);
    const __m256d dot = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(gfx, _mm256_mul_pd(Gx, inv)),
                                                    _mm256_mul_pd(gfy, _mm256_mul_pd(Gy, inv))),
                                      _mm256_mul_pd(gfz, _mm256_mul_pd(Gz, inv)));
    const __m256d s = _mm256_and_pd(mask, _mm256_mul_pd(lk, dot));
    const __m256d ex = _mm256_mul_pd(s, Gx), ey = _mm256_mul_pd(s, Gy), ez = _mm256_mul_pd(s, Gz);
    Fx = _mm256_add_pd(Fx, ex);
    Fy = _mm256_add_pd(Fy, ey);
    Fz = _mm256_add_pd(Fz, ez);
    Mx = _mm256_add_pd(Mx, _mm256_sub_pd(_mm256_mul_pd(Y, ez), _mm256_mul_pd(Z, ey)));
    My = _mm256_add_pd(My, _mm256_sub_pd(_mm256_mul_pd(Z, ex), _mm256_mul_pd(X, ez)));
    Mz = _mm256_add_pd(Mz, _mm256_sub_pd(_mm256_mul_pd(X, ey), _mm256_mul_pd(Y, ex)));
  }
  alignas(32) double t[6][4];
  _mm256_store_pd(t[0], Fx);
  _mm256_store_pd(t[1], Fy);
  _mm256_store_pd(t[2], Fz);
  _mm256_store_pd(t[3], Mx);
  _mm256_store_pd(t[4], My);
  _mm256_store_pd(t[5], Mz);
  for (int k = 0; k < 4; ++k) {
    F += Vec3(t[0][k], t[1][k], t[2][k]);
    M += Vec3(t[3][k], t[4][k], t[5][k]);
  }
  leak_scalar(j, n, x, y, z, phi, gx, gy, gz, r, leak, adj_f, aF, aT, F, M);
}
#endif

}  // namespace

void accumulate_leak_block(int n, const double* x, const double* y, const double* z, const double* phi,
                           const double* gx, const double* gy, const double* gz, double r, double leak,
                           const double* adj_f, const Vec3& aF, const Vec3& aT, Vec3& F, Vec3& M) {
  if (leak == 0) return;
#ifdef GRASPD_HAVE_AVX2_PATH
  if (__builtin_cpu_supports("avx2")) {
    leak_avx2(n, x, y, z, phi, gx, gy, gz, r, leak, adj_f, aF, aT, F, M);
    return;
  }
#endif
  leak_scalar(0, n, x, y, z, phi, gx, gy, gz, r, leak, adj_f, aF, aT, F, M);
}

}  // namespace graspd
