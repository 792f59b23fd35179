// SDF samples (value and gradient) of many points at once: AVX2 lanes where the CPU
// has them (chosen at run time), scalar otherwise. Bitwise the same results as
// sdf_sample<false> (no fused multiply-add; the same operations in the same order).
#pragma once
#include "sdf/grid.hpp"

namespace graspd {

// points (n x 3) as SoA: x, y, z (n each) [m]; out: phi, gx, gy, gz (n each).
void sdf_sample_block(const SdfGrid& g, int n, const double* x, const double* y, const double* z, double* phi,
                      double* gx, double* gy, double* gz);

bool sdf_sample_block_uses_avx2();

}  // namespace graspd
