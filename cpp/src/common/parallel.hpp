// Thread counts of the library's OpenMP regions: a per-call count where a call takes one
// (synthesis options), else the calling thread's default (graspd_set_num_threads: one per
// calling thread, no state shared between threads).
#pragma once
#include <exception>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace graspd {

void set_num_threads(int n);       // this thread's default; 0 = OpenMP default
int num_threads(int requested = 0);  // effective count (>= 1): requested if > 0, else the default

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
