#include "synth/relaxed_kernel.hpp"

#include <atomic>

#include "common/cpu_features.hpp"
#include "common/lanes_scalar.hpp"
#include "common/lanes_vec3.hpp"

namespace graspd {
namespace {
#include "synth/relaxed_kernel.inl"

std::atomic<bool> g_allow_avx2{true};
}  // namespace

bool relaxed_kernel_uses_avx2() {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  return cpu_has_avx2_fma() && g_allow_avx2.load(std::memory_order_relaxed);
#else
  return false;
#endif
}

void relaxed_kernel_allow_avx2(bool allow) { g_allow_avx2.store(allow, std::memory_order_relaxed); }

void relaxed_forward(const RelaxedConsts& c, const RelaxedPoints& p, RelaxedSums& out) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (relaxed_kernel_uses_avx2()) return relaxed_forward_avx2(c, p, out);
#endif
  forward_lanes<ScalarLanes>(c, p, out);
}

void relaxed_adjoint(const RelaxedConsts& c, const RelaxedPoints& p, const RelaxedAdjoint& a, double* adj_lam,
                     double* ax, double* ay, double* az) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (relaxed_kernel_uses_avx2()) return relaxed_adjoint_avx2(c, p, a, adj_lam, ax, ay, az);
#endif
  adjoint_lanes<ScalarLanes>(c, p, a, adj_lam, ax, ay, az);
}

}  // namespace graspd
