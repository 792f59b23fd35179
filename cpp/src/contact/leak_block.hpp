// The adjoint of the points that do not touch (d >= 0), many at once: their force is zero,
// only the leaked normal-force gradient alpha k_n (gf . n) grad phi flows back (as in
// contact_force_adj). AVX2 lanes where the CPU has them, scalar otherwise.
#pragma once
#include "common/math.hpp"

namespace graspd {

// Points j in [0, n) with phi[j] - r >= 0 and |grad| > 1e-12 contribute
//   gx_j = leak (gf_j . grad_j / |grad_j|) grad_j,  gf_j = adj_f[j] + aF + aT x x_j
// to F += sum gx_j and M += sum x_j x gx_j. x, y, z, phi, gx, gy, gz: (n) SoA; adj_f:
// (n x 3) or null.
void accumulate_leak_block(int n, const double* x, const double* y, const double* z, const double* phi,
                           const double* gx, const double* gy, const double* gz, double r, double leak,
                           const double* adj_f, const Vec3& aF, const Vec3& aT, Vec3& F, Vec3& M);

}  // namespace graspd
