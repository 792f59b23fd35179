// Thread count used by every OpenMP region of the library (graspd_set_num_threads).
#pragma once
#ifdef _OPENMP
#include <omp.h>
#endif

namespace graspd {

void set_num_threads(int n);  // 0 = OpenMP default
int num_threads();            // effective count (>= 1)

}  // namespace graspd
