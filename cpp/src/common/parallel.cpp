#include "common/parallel.hpp"

namespace graspd {

// The calling thread's default: each thread that calls into the library has its own, so
// concurrent callers never see each other's setting.
static thread_local int t_threads = 0;

void set_num_threads(int n) { t_threads = n < 0 ? 0 : n; }

int num_threads(int requested) {
  const int n = requested > 0 ? requested : t_threads;
  if (n > 0) return n;
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace graspd
