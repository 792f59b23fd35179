// The contact kernels in four AVX2 lanes. This unit is compiled with -mavx2 -mfma
// (CMakeLists.txt) and reached only after a run-time CPU check (contact_block.cpp); it
// includes no header with inline code of its own (the lane traits, and <cmath> for the
// one-lane tail), so nothing built for AVX2 leaks into the
// rest of the library. A tail of fewer than four points goes one lane at a time.
#include "common/lanes_avx2.hpp"
#include "common/lanes_scalar.hpp"
#include "common/lanes_vec3.hpp"
#include "contact/contact_block.hpp"

namespace graspd {
namespace {
#include "contact/contact_block.inl"
}  // namespace

void contact_block_avx2(const ContactConsts& c, const ContactPoints& p, double* forces, double* phi_out,
                        double F[3], double M[3]) {
  const int n4 = p.n & ~3;
  contact_block_lanes<Avx2Lanes>(c, p, 0, n4, forces, phi_out, F, M);
  contact_block_lanes<ScalarLanes>(c, p, n4, p.n, forces, phi_out, F, M);
}

void adj_contact_block_avx2(const ContactConsts& c, const ContactPoints& p, const double* adj_forces,
                            double* forces_out, double F[3], double M[3]) {
  const int n4 = p.n & ~3;
  adj_contact_block_lanes<Avx2Lanes>(c, p, 0, n4, adj_forces, forces_out, F, M);
  adj_contact_block_lanes<ScalarLanes>(c, p, n4, p.n, adj_forces, forces_out, F, M);
}

}  // namespace graspd
