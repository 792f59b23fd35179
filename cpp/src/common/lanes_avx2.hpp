// Four double lanes in AVX2 registers: the lane traits of common/lanes_scalar.hpp for
// kernels compiled with -mavx2 -mfma. Include only from such a translation unit, and keep
// everything it defines internal to that unit (anonymous namespace), so no code built for
// AVX2 is ever linked where the CPU may lack it.
#pragma once
#include <immintrin.h>

#include <cstdint>
#include <cstring>

namespace graspd {
namespace {

struct Avx2Lanes {
  static constexpr int W = 4;
  struct V {
    __m256d v;
  };
  struct M {
    __m256d m;
  };
  static V set1(double x) { return {_mm256_set1_pd(x)}; }
  static V load(const double* p) { return {_mm256_loadu_pd(p)}; }
  static void store(double* p, V a) { _mm256_storeu_pd(p, a.v); }
  static V sqrt(V a) { return {_mm256_sqrt_pd(a.v)}; }
  static V sel(M m, V a, V b) { return {_mm256_blendv_pd(b.v, a.v, m.m)}; }
  static M lt(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
  static M gt(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
  static M le(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)}; }
  static M ge(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
  static M nge(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_NGE_UQ)}; }  // true for NaN
  static M ne(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_NEQ_UQ)}; }  // true for NaN, as a != b
  static M both(M a, M b) { return {_mm256_and_pd(a.m, b.m)}; }
  static bool none(M a) { return _mm256_movemask_pd(a.m) == 0; }
  static double sum(V a) {
    const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(a.v), _mm256_extractf128_pd(a.v, 1));
    return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
  }
  // Four rows of three (p[0..11]) <-> x, y, z lanes, by three 256-bit loads or stores and
  // shuffles: a = (x0 y0 z0 x1), b = (y1 z1 x2 y2), c = (z2 x3 y3 z3).
  static void load_rows3(const double* p, V& x, V& y, V& z) {
    const __m256d a = _mm256_loadu_pd(p), b = _mm256_loadu_pd(p + 4), c = _mm256_loadu_pd(p + 8);
    const __m256d ac = _mm256_permute2f128_pd(a, c, 0x21);  // (z0 x1 z2 x3)
    const __m256d ab = _mm256_permute2f128_pd(a, b, 0x30);  // (x0 y0 x2 y2)
    const __m256d bc = _mm256_permute2f128_pd(b, c, 0x30);  // (y1 z1 y3 z3)
    x.v = _mm256_shuffle_pd(ab, ac, 0b1010);  // (x0 x1 x2 x3)
    y.v = _mm256_shuffle_pd(ab, bc, 0b0101);  // (y0 y1 y2 y3)
    z.v = _mm256_shuffle_pd(ac, bc, 0b1010);  // (z0 z1 z2 z3)
  }
  static void store_rows3(double* p, V x, V y, V z) {
    const __m256d ab = _mm256_shuffle_pd(x.v, y.v, 0b0000);  // (x0 y0 x2 y2)
    const __m256d ac = _mm256_shuffle_pd(z.v, x.v, 0b1010);  // (z0 x1 z2 x3)
    const __m256d bc = _mm256_shuffle_pd(y.v, z.v, 0b1111);  // (y1 z1 y3 z3)
    _mm256_storeu_pd(p, _mm256_permute2f128_pd(ab, ac, 0x20));      // (x0 y0 z0 x1)
    _mm256_storeu_pd(p + 4, _mm256_permute2f128_pd(bc, ab, 0x30));  // (y1 z1 x2 y2)
    _mm256_storeu_pd(p + 8, _mm256_permute2f128_pd(ac, bc, 0x31));  // (z2 x3 y3 z3)
  }
  static void zero_rows3(double* p) {
    const __m256d z = _mm256_setzero_pd();
    _mm256_storeu_pd(p, z), _mm256_storeu_pd(p + 4, z), _mm256_storeu_pd(p + 8, z);
  }
  static M flag(const unsigned char* p, int bit) {  // p[0..3]
    const __m256i k = _mm256_set1_epi64x(bit);
    return {_mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(bytes(p), k), k))};
  }
  static M flag_not_all(const unsigned char* p, int bits) {
    const __m256i k = _mm256_set1_epi64x(bits);
    const __m256i all = _mm256_cmpeq_epi64(_mm256_and_si256(bytes(p), k), k);
    return {_mm256_castsi256_pd(_mm256_xor_si256(all, _mm256_set1_epi64x(-1)))};
  }
  static __m256i bytes(const unsigned char* p) {  // p[0..3], one a lane
    int32_t w;
    std::memcpy(&w, p, 4);
    return _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(w));
  }
};

inline Avx2Lanes::V operator+(Avx2Lanes::V a, Avx2Lanes::V b) { return {_mm256_add_pd(a.v, b.v)}; }
inline Avx2Lanes::V operator-(Avx2Lanes::V a, Avx2Lanes::V b) { return {_mm256_sub_pd(a.v, b.v)}; }
inline Avx2Lanes::V operator*(Avx2Lanes::V a, Avx2Lanes::V b) { return {_mm256_mul_pd(a.v, b.v)}; }
inline Avx2Lanes::V operator/(Avx2Lanes::V a, Avx2Lanes::V b) { return {_mm256_div_pd(a.v, b.v)}; }
inline Avx2Lanes::V operator-(Avx2Lanes::V a) { return {_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))}; }

}  // namespace
}  // namespace graspd
