// The relaxed objective's point loops in four AVX2 lanes. This unit is compiled with
// -mavx2 -mfma (CMakeLists.txt) and reached only after a run-time CPU check
// (relaxed_kernel.cpp); it includes no header with inline code of its own, so nothing
// built for AVX2 leaks into the rest of the library.
#include "common/lanes_avx2.hpp"
#include "common/lanes_vec3.hpp"
#include "synth/relaxed_kernel.hpp"

namespace graspd {
namespace {
#include "synth/relaxed_kernel.inl"
}  // namespace

void relaxed_sums_avx2(const RelaxedConsts& c, const RelaxedPoints& p, RelaxedSums& out) {
  relaxed_sums_lanes<Avx2Lanes>(c, p, out);
}

void adj_relaxed_sums_avx2(const RelaxedConsts& c, const RelaxedPoints& p, const RelaxedAdjoint& a, double* adj_lam,
                           double* ax, double* ay, double* az) {
  adj_relaxed_sums_lanes<Avx2Lanes>(c, p, a, adj_lam, ax, ay, az);
}

}  // namespace graspd
