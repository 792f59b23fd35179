// Thread count used by every OpenMP region of the library (graspd_set_num_threads).
#pragma once
#include <exception>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace graspd {

void set_num_threads(int n);  // 0 = OpenMP default
int num_threads();            // effective count (>= 1)

// Collects the first exception thrown inside an OpenMP region (exceptions must not
// leave one); rethrow() after the region.
class RegionErrors {
 public:
  template <typename Fn>
  void run(Fn&& fn) {
    try {
      fn();
    } catch (...) {
#pragma omp critical(graspd_region_errors)
      if (!first_) first_ = std::current_exception();
    }
  }
  void rethrow() const {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  std::exception_ptr first_;
};

}  // namespace graspd
