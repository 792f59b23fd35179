// An allocator for large arrays read at random (SDF grids): blocks of 2 MiB or more are
// aligned to 2 MiB and offered to the kernel for transparent huge pages, so random reads
// across a grid of tens of MB do not miss the TLB at every corner (measured: the SDF
// samples of a synthesis step took 3x longer on 4 KiB pages). Elsewhere, plain new.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace graspd {

template <class T>
struct LargePageAllocator {
  using value_type = T;
  static constexpr size_t kHuge = size_t(2) << 20;
  LargePageAllocator() = default;
  template <class U>
  LargePageAllocator(const LargePageAllocator<U>&) {}
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return static_cast<T*>(::operator new(bytes));
    const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = std::aligned_alloc(kHuge, rounded);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without it, ordinary pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHuge)
      ::operator delete(p);
    else
      std::free(p);
  }
  template <class U>
  bool operator==(const LargePageAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const LargePageAllocator<U>&) const { return false; }
};

}  // namespace graspd
