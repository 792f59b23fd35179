#include "common/parallel.hpp"

#include <atomic>

namespace graspd {

static std::atomic<int> g_threads{0};

void set_num_threads(int n) { g_threads = n < 0 ? 0 : n; }

int num_threads() {
  const int n = g_threads.load();
  if (n > 0) return n;
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace graspd
