#include "contact/contact_block.hpp"

#include <atomic>

#include "common/cpu_features.hpp"
#include "common/lanes_scalar.hpp"
#include "common/lanes_vec3.hpp"

namespace graspd {
namespace {
#include "contact/contact_block.inl"

std::atomic<bool> g_allow_avx2{true};
}  // namespace

bool contact_block_uses_avx2() {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  return cpu_has_avx2_fma() && g_allow_avx2.load(std::memory_order_relaxed);
#else
  return false;
#endif
}

void contact_block_allow_avx2(bool allow) { g_allow_avx2.store(allow, std::memory_order_relaxed); }

void contact_block_forward(const ContactConsts& c, const ContactPoints& p, double* forces, double* phi_out,
                           double F[3], double M[3]) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (contact_block_uses_avx2()) return contact_block_forward_avx2(c, p, forces, phi_out, F, M);
#endif
  forward_lanes<ScalarLanes>(c, p, 0, p.n, forces, phi_out, F, M);
}

void contact_block_adjoint(const ContactConsts& c, const ContactPoints& p, const double* adj_forces,
                           double* forces_out, double F[3], double M[3]) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (contact_block_uses_avx2()) return contact_block_adjoint_avx2(c, p, adj_forces, forces_out, F, M);
#endif
  adjoint_lanes<ScalarLanes>(c, p, 0, p.n, adj_forces, forces_out, F, M);
}

}  // namespace graspd
