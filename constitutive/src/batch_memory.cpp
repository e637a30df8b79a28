// Memory for the batched APIs' arrays (batch_memory.hpp).
#include "lode/constitutive/batch_memory.hpp"

#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#elif defined(_WIN32)
#include <malloc.h>
#endif

namespace lode::constitutive {

namespace {

#if defined(__linux__) && defined(MADV_HUGEPAGE)
constexpr bool kCanAdvise = true;
#else
constexpr bool kCanAdvise = false;
#endif

// Rounds up to a multiple of `to` (a power of two); false if that overflows.
bool RoundUp(std::size_t bytes, std::size_t to, std::size_t* out) {
  if (bytes > std::numeric_limits<std::size_t>::max() - (to - 1)) return false;
  *out = (bytes + to - 1) & ~(to - 1);
  return true;
}

}  // namespace

bool HugePagesAdvised(std::size_t bytes) noexcept {
  return kCanAdvise && bytes >= kHugePageBytes;
}

void* AllocateBatchMemory(std::size_t bytes) {
  if (bytes == 0) return nullptr;
  const std::size_t align = bytes >= kHugePageBytes ? kHugePageBytes : kBatchMemoryAlignment;
  std::size_t size = 0;
  if (!RoundUp(bytes, align, &size)) throw std::bad_alloc();
#if defined(_WIN32)
  void* p = _aligned_malloc(size, align);  // (MSVC has no std::aligned_alloc)
#else
  void* p = std::aligned_alloc(align, size);  // (size is a multiple of align, as C++17 asks)
#endif
  if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Advice only: a kernel without transparent huge pages refuses it (EINVAL), and the memory
  // is then ordinary; nothing to report.
  if (HugePagesAdvised(bytes)) (void)madvise(p, size, MADV_HUGEPAGE);
#endif
  return p;
}

void FreeBatchMemory(void* p) noexcept {
#if defined(_WIN32)
  _aligned_free(p);
#else
  std::free(p);
#endif
}

}  // namespace lode::constitutive
