#include "kinematics/transform_points.hpp"

#include "common/cpu_features.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define GRASPD_HAVE_AVX2_PATH 1
#endif

namespace graspd {
namespace {

void transform_scalar(const Pose& T, int begin, int n, const double* lx, const double* ly, const double* lz,
                      double* x, double* y, double* z) {
  for (int i = begin; i < n; ++i) {
    const Vec3 p = T.apply(Vec3(lx[i], ly[i], lz[i]));
    x[i] = p.x(), y[i] = p.y(), z[i] = p.z();
  }
}

#ifdef GRASPD_HAVE_AVX2_PATH
// Only AVX2 (no FMA: no contraction of a * b + c), and the sums in the order of Eigen's
// 3 x 3 product as the library is built (x86-64, two-double packets): rows 0 and 1 as
// ((r0 a + r1 b) + r2 c), row 2 as (r0 a + (r1 b + r2 c)), then + t. The test
// transform_points_matches_pose_apply checks this bitwise.
__attribute__((target("avx2"))) void transform_avx2(const Pose& T, int n, const double* lx, const double* ly,
                                                    const double* lz, double* x, double* y, double* z) {
  __m256d r[3][3], t[3];
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) r[i][k] = _mm256_set1_pd(T.R(i, k));
    t[i] = _mm256_set1_pd(T.p[i]);
  }
  double* out[3] = {x, y, z};
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const __m256d a = _mm256_loadu_pd(lx + j), b = _mm256_loadu_pd(ly + j), c = _mm256_loadu_pd(lz + j);
    for (int i = 0; i < 2; ++i) {
      const __m256d s = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(r[i][0], a), _mm256_mul_pd(r[i][1], b)),
                                      _mm256_mul_pd(r[i][2], c));
      _mm256_storeu_pd(out[i] + j, _mm256_add_pd(s, t[i]));
    }
    const __m256d s = _mm256_add_pd(_mm256_mul_pd(r[2][0], a),
                                    _mm256_add_pd(_mm256_mul_pd(r[2][1], b), _mm256_mul_pd(r[2][2], c)));
    _mm256_storeu_pd(z + j, _mm256_add_pd(s, t[2]));
  }
  transform_scalar(T, j, n, lx, ly, lz, x, y, z);
}
#endif

}  // namespace

void transform_points(const Pose& T, int n, const double* lx, const double* ly, const double* lz, double* x,
                      double* y, double* z) {
#ifdef GRASPD_HAVE_AVX2_PATH
  if (cpu_has_avx2()) return transform_avx2(T, n, lx, ly, lz, x, y, z);
#endif
  transform_scalar(T, 0, n, lx, ly, lz, x, y, z);
}

}  // namespace graspd
