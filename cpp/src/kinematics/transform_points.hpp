// Many points through one rigid transform, as structure of arrays: x = R l + t, bitwise
// what Pose::apply gives point by point (so the points of the contact kernels are the
// points of every other part of the library). AVX2 lanes where the CPU has them.
// synth/energy.cpp keeps its own loop for the synthesis points: the same x = R l + t, its
// z rounded differently from Pose::apply, so synthesized grasps stay as documented.
#pragma once
#include "common/math.hpp"

namespace graspd {

// l: lx, ly, lz (n each) [m]; x: x, y, z (n each) [m].
void transform_points(const Pose& T, int n, const double* lx, const double* ly, const double* lz, double* x,
                      double* y, double* z);

}  // namespace graspd
