// Net wrench of point forces about a centre, forward and adjoint side by side:
//   wrench = (sum_i f_i [N], sum_i (x_i - c) x f_i [N m]).
#pragma once
#include <cstdint>

#include "common/math.hpp"

namespace graspd {

// points (n x 3) [m], forces (n x 3) [N], row-major; center (3) [m] -> out (6), overwritten.
void wrench(const double* points, const double* forces, int64_t n, const Vec3& center, double* out);

// Adjoint in Warp's order: adj_points, adj_forces: (n x 3, each may be null) += given
// adj_wrench (6). The wrench is bilinear, so nothing of the forward pass is kept.
void adj_wrench(const double* points, const double* forces, int64_t n, const Vec3& center, double* adj_points,
                double* adj_forces, const double* adj_wrench);

}  // namespace graspd
