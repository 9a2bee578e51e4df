#pragma once
// Large host buffers (cost volumes, SGM's sums) on transparent huge pages where the kernel
// offers them on request (/sys/kernel/mm/transparent_hugepage/enabled: madvise or always).
//
// Why: the first touch of fresh memory faults once per 4 KiB page, and on a virtual
// machine a fault can cost microseconds. On the development VM, zeroing a fresh 119 MB
// vector (a KITTI-size SGM volume) took 250 ms, against 31 ms for SGM's four-path sweep
// that fills it; 2 MiB pages fault 512 times less often. Where huge pages are off, the
// request is ignored and the buffer is ordinary memory: the contents never depend on it.
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

namespace matchboost {

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

template <typename T>
struct HugePageAllocator {
  static_assert(alignof(T) <= alignof(std::max_align_t), "malloc's alignment must suffice");
  using value_type = T;
  // Smaller buffers gain little and would waste most of a huge page.
  static constexpr std::size_t kThresholdBytes = 4 * kHugePageBytes;

  HugePageAllocator() noexcept = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T) - kHugePageBytes) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kThresholdBytes) {
      void* p = std::malloc(bytes == 0 ? 1 : bytes);
      if (p == nullptr) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
    const std::size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
    if (p == nullptr) throw std::bad_alloc();
    // A hint, not a requirement: its failure (no THP in this kernel) leaves ordinary pages.
    static_cast<void>(::madvise(p, rounded, MADV_HUGEPAGE));
    return static_cast<T*>(p);
  }

  void deallocate(T* p, std::size_t) noexcept { std::free(p); }  // both kinds come from the malloc family

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

// A vector for volumes: std::vector's interface, huge pages underneath.
template <typename T>
using LargeBuffer = std::vector<T, HugePageAllocator<T>>;

}  // namespace matchboost
