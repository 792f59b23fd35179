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
  static M ne(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_NEQ_UQ)}; }  // true for NaN, as a != b
  static M both(M a, M b) { return {_mm256_and_pd(a.m, b.m)}; }
  static bool none(M a) { return _mm256_movemask_pd(a.m) == 0; }
  static double sum(V a) {
    const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(a.v), _mm256_extractf128_pd(a.v, 1));
    return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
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
