// SDF samples (value and gradient) of many points at once: AVX2 lanes where the CPU
// has them (chosen at run time), scalar otherwise. Bitwise the same results as
// sdf_sample<false> (no fused multiply-add; the same operations in the same order).
#pragma once
#include "sdf/grid.hpp"

namespace graspd {

// Optional second-derivative outputs (n each; all null or all set): the SdfSample fields
// txy, txz, tyz, e (ex, ey, ez), dist and the in-grid flags (bit k = axis k). Where a point
// is inside the grid (in = 7), e and dist are 0 and the sampler may leave them unwritten
// (it does for whole lane groups of four inside): read them only where in != 7.
struct SdfBlockHessian {
  double *txy = nullptr, *txz = nullptr, *tyz = nullptr, *ex = nullptr, *ey = nullptr, *ez = nullptr,
         *dist = nullptr;
  unsigned char* in = nullptr;
  // The full sample of point j, as sdf_sample<true> gives it.
  SdfSample sample(int j, double phi, const Vec3& grad) const {
    SdfSample s;
    s.phi = phi;
    s.grad = grad;
    s.txy = txy[j];
    s.txz = txz[j];
    s.tyz = tyz[j];
    for (int k = 0; k < 3; ++k) s.in[k] = (in[j] >> k) & 1;
    const bool inside = in[j] == 7;
    s.e = inside ? Vec3::Zero() : Vec3(ex[j], ey[j], ez[j]);
    s.dist = inside ? 0.0 : dist[j];
    return s;
  }
};

// The cells of the last call's points and their corner values, for points sampled again
// and again as they move (synthesis: 5 of 6 stay in their cell from one step to the
// next). Point i's corners are read from the grid only when its cell changed, from here
// otherwise: random reads across the grid become a stream. The caller keeps it with the
// points, for one grid; cell = -1 for "none yet".
struct SdfCornerCache {
  int32_t* cell = nullptr;    // (n) node index of the cell's first corner
  float* corners = nullptr;   // (n x 8) the cell's corner values, x fastest
};

// points (n x 3) as SoA: x, y, z (n each) [m]; out: phi, gx, gy, gz (n each); hess may be null,
// cache too (results are the same with or without it).
void sdf_sample_block(const SdfGrid& g, int n, const double* x, const double* y, const double* z, double* phi,
                      double* gx, double* gy, double* gz, const SdfBlockHessian* hess = nullptr,
                      SdfCornerCache* cache = nullptr);

bool sdf_sample_block_uses_avx2();

}  // namespace graspd
