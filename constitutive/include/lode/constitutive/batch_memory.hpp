#pragma once
// Memory for the arrays of the batched APIs (rates, pressures, stresses, tangents of many
// points): what a caller should allocate them with when they are large.
//
// At 10^6 points the rates, pressures and stresses alone take 152 MB. With the usual 4 KiB
// pages a pass over them touches ~37 000 pages, and each first touch of a page in a pass is a
// TLB miss (a page walk, costlier still in a virtual machine). Transparent huge pages (2 MiB)
// remove nearly all of them: on the Xeon VM of docs/constitutive.md, stress + Mandel tangent
// over 10^6 points took 3.5-4.5 ns less per point (about 9 %) with the arrays on huge pages.
// The library cannot choose the pages of arrays that the caller owns; these functions let a
// caller do it in one line.
//
//   AllocateBatchMemory(bytes)  aligned to kBatchMemoryAlignment (one cache line, the
//     widest vector) and, from kHugePageBytes up, to a huge page, with the size rounded up to
//     whole huge pages and the kernel advised to back it with huge pages (Linux
//     madvise(MADV_HUGEPAGE); honoured when /sys/kernel/mm/transparent_hugepage/enabled is
//     "always" or "madvise", and when the kernel finds free 2 MiB frames; elsewhere the
//     memory is ordinary, just aligned). bytes = 0 gives nullptr. Throws std::bad_alloc.
//   FreeBatchMemory(p)  releases it (p may be null).
//   BatchAllocator<T>, BatchVector<T>  the same as a standard allocator, for std::vector.
//   HugePagesAdvised(bytes)  whether an allocation of that size is advised to huge pages on
//     this build (Linux with MADV_HUGEPAGE); whether the kernel honours the advice is its
//     own decision (AnonHugePages in /proc/self/smaps shows it).
//
// The memory is not initialised; std::vector value-initialises it, which is also the first
// touch that places the pages (so the advice is given before any page exists).

#include <cstddef>
#include <limits>
#include <new>
#include <vector>

namespace lode::constitutive {

inline constexpr std::size_t kBatchMemoryAlignment = 64;
inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;  // 2 MiB (x86-64, arm64)

void* AllocateBatchMemory(std::size_t bytes);
void FreeBatchMemory(void* p) noexcept;
bool HugePagesAdvised(std::size_t bytes) noexcept;

template <typename T>
class BatchAllocator {
 public:
  // The Allocator requirements name value_type, allocate and deallocate.
  using value_type = T;  // NOLINT(readability-identifier-naming)
  BatchAllocator() noexcept = default;
  template <typename U>
  BatchAllocator(const BatchAllocator<U>&) noexcept {}  // NOLINT: allocator conversion
  T* allocate(std::size_t n) {                          // NOLINT(readability-identifier-naming)
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(AllocateBatchMemory(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t) noexcept {  // NOLINT(readability-identifier-naming)
    FreeBatchMemory(p);
  }
  template <typename U>
  bool operator==(const BatchAllocator<U>&) const noexcept {
    return true;
  }
};

template <typename T>
using BatchVector = std::vector<T, BatchAllocator<T>>;

}  // namespace lode::constitutive
