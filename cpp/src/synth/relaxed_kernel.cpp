#include "synth/relaxed_kernel.hpp"

#include "common/cpu_features.hpp"
#include "common/lanes_scalar.hpp"
#include "common/lanes_vec3.hpp"

namespace graspd {
namespace {
#include "synth/relaxed_kernel.inl"
}  // namespace

bool relaxed_kernel_uses_avx2(Simd simd) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  return simd == Simd::kAuto && cpu_has_avx2_fma();
#else
  return false;
#endif
}

void relaxed_sums(const RelaxedConsts& c, const RelaxedPoints& p, RelaxedSums& out, Simd simd) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (relaxed_kernel_uses_avx2(simd)) return relaxed_sums_avx2(c, p, out);
#endif
  relaxed_sums_lanes<ScalarLanes>(c, p, out);
}

void adj_relaxed_sums(const RelaxedConsts& c, const RelaxedPoints& p, const RelaxedAdjoint& a, double* adj_lam,
                      double* ax, double* ay, double* az, Simd simd) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (relaxed_kernel_uses_avx2(simd)) return adj_relaxed_sums_avx2(c, p, a, adj_lam, ax, ay, az);
#endif
  adj_relaxed_sums_lanes<ScalarLanes>(c, p, a, adj_lam, ax, ay, az);
}

}  // namespace graspd
