#include "contact/contact_block.hpp"

#include "common/cpu_features.hpp"
#include "common/lanes_scalar.hpp"
#include "common/lanes_vec3.hpp"

namespace graspd {
namespace {
#include "contact/contact_block.inl"
}  // namespace

bool contact_block_uses_avx2(Simd simd) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  return simd == Simd::kAuto && cpu_has_avx2_fma();
#else
  return false;
#endif
}

void contact_block(const ContactConsts& c, const ContactPoints& p, double* forces, double* phi_out, double F[3],
                   double M[3], Simd simd) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (contact_block_uses_avx2(simd)) return contact_block_avx2(c, p, forces, phi_out, F, M);
#endif
  contact_block_lanes<ScalarLanes>(c, p, 0, p.n, forces, phi_out, F, M);
}

void adj_contact_block(const ContactConsts& c, const ContactPoints& p, const double* adj_forces, double* forces_out,
                       double F[3], double M[3], Simd simd) {
#if defined(GRASPD_HAVE_AVX2_KERNELS)
  if (contact_block_uses_avx2(simd)) return adj_contact_block_avx2(c, p, adj_forces, forces_out, F, M);
#endif
  adj_contact_block_lanes<ScalarLanes>(c, p, 0, p.n, adj_forces, forces_out, F, M);
}

}  // namespace graspd
