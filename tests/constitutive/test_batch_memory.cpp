// Memory for the batched APIs' arrays (batch_memory.hpp): alignment, sizes, errors, the
// huge-page advice, and a batch evaluated in it.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "lode/constitutive/batch_memory.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lc = lode::constitutive;

namespace {

bool Aligned(const void* p, std::size_t a) {
  return reinterpret_cast<std::uintptr_t>(p) % a == 0;
}

// The "THPeligible" field of the /proc/self/smaps mapping that holds p: 1 when the kernel may
// back it with transparent huge pages, 0 when not, -1 when the file or field is missing.
int ThpEligible(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const auto addr = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    unsigned long long lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {  // a mapping's first line
      inside = lo <= addr && addr < hi;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
}

// The selected mode of /sys/kernel/mm/transparent_hugepage/enabled ("always", "madvise",
// "never"), or "" where there is none.
std::string ThpMode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string text;
  std::getline(f, text);
  const auto a = text.find('['), b = text.find(']');
  return a == std::string::npos || b == std::string::npos ? "" : text.substr(a + 1, b - a - 1);
}

}  // namespace

TEST(BatchMemory, AlignedToCacheLinesAndHugePagesAndWritable) {
  const std::size_t sizes[] = {1,
                               63,
                               64,
                               65,
                               4096,
                               lc::kHugePageBytes - 1,
                               lc::kHugePageBytes,
                               lc::kHugePageBytes + 1,
                               5 * lc::kHugePageBytes + 3};
  for (const std::size_t bytes : sizes) {
    SCOPED_TRACE(bytes);
    void* p = lc::AllocateBatchMemory(bytes);
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(Aligned(p, lc::kBatchMemoryAlignment));
    if (bytes >= lc::kHugePageBytes) {
      EXPECT_TRUE(Aligned(p, lc::kHugePageBytes));
    }
    std::memset(p, 0xA5, bytes);  // every requested byte is usable (ASan checks the bounds)
    EXPECT_EQ(static_cast<unsigned char*>(p)[bytes - 1], 0xA5);
    lc::FreeBatchMemory(p);
  }
}

TEST(BatchMemory, ZeroBytesNullAndOverflowThrows) {
  EXPECT_EQ(lc::AllocateBatchMemory(0), nullptr);
  lc::FreeBatchMemory(nullptr);  // allowed
  EXPECT_THROW(lc::AllocateBatchMemory(std::numeric_limits<std::size_t>::max()), std::bad_alloc);
  lc::BatchAllocator<double> a;
  EXPECT_THROW(a.allocate(std::numeric_limits<std::size_t>::max() / 4), std::bad_array_new_length);
}

// Where the kernel offers transparent huge pages only on request ("madvise"), a large
// allocation is eligible for them only because allocate_batch_memory asked: this fails if the
// advice is not given. (With "always" every mapping is eligible; with "never" none is.)
TEST(BatchMemory, LargeAllocationsAreAdvisedToHugePages) {
  if (!lc::HugePagesAdvised(lc::kHugePageBytes)) GTEST_SKIP() << "no MADV_HUGEPAGE here";
  EXPECT_FALSE(lc::HugePagesAdvised(lc::kHugePageBytes - 1));
  const std::string mode = ThpMode();
  if (mode != "madvise" && mode != "always") GTEST_SKIP() << "transparent huge pages: " << mode;
  lc::BatchVector<double> big(4 * lc::kHugePageBytes / sizeof(double), 1.0);
  const int eligible = ThpEligible(big.data());
  if (eligible < 0) GTEST_SKIP() << "no THPeligible field in /proc/self/smaps";
  EXPECT_EQ(eligible, 1) << "mode " << mode;
  if (mode == "madvise") {  // and an ordinary allocation of the same size is not
    std::vector<char> plain(4 * lc::kHugePageBytes, 1);
    EXPECT_EQ(ThpEligible(plain.data()), 0);
  }
}

// The batched law writes into and reads from BatchVector arrays like any others (same bits as
// into std::vector).
TEST(BatchMemory, BatchVectorHoldsABatch) {
  const lc::TensorialLaw law(lc::RheologyModel::Separable(lc::EnvelopeKind::kMn, {0.3, 0.6, 0.5}));
  const std::size_t n = 100;
  lc::BatchVector<double> rate(9 * n), pressure(n), stress(9 * n), mandel(36 * n);
  std::vector<double> stress_ref(9 * n), mandel_ref(36 * n);
  for (std::size_t p = 0; p < n; ++p) {
    const double e = 1e-3 * (1.0 + static_cast<double>(p));
    const double d[9] = {e, 0.3 * e, 0.0, 0.3 * e, -0.4 * e, 0.1 * e, 0.0, 0.1 * e, -0.6 * e};
    for (int i = 0; i < 9; ++i) rate[9 * p + i] = d[i];
    pressure[p] = 1.0 + 0.01 * static_cast<double>(p);
  }
  lc::BatchOutput out, ref;
  out.stress = stress.data();
  out.tangent_mandel = mandel.data();
  ref.stress = stress_ref.data();
  ref.tangent_mandel = mandel_ref.data();
  EXPECT_EQ(law.EvaluateBatch(n, rate.data(), pressure.data(), out), 0u);
  const std::vector<double> rate_copy(rate.begin(), rate.end());
  const std::vector<double> p_copy(pressure.begin(), pressure.end());
  EXPECT_EQ(law.EvaluateBatch(n, rate_copy.data(), p_copy.data(), ref), 0u);
  EXPECT_EQ(std::memcmp(stress.data(), stress_ref.data(), 9 * n * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(mandel.data(), mandel_ref.data(), 36 * n * sizeof(double)), 0);
}
