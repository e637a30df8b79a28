// Run-time choice of the blocked kernels' instruction set (kernel_isa.hpp).
#include "lode/constitutive/kernel_isa.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace lode::constitutive {

std::string_view ToString(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::kBaseline:
      return "baseline";
    case KernelIsa::kAvx2:
      return "avx2";
    case KernelIsa::kAvx512:
      return "avx512";
  }
  return "?";
}

KernelIsa KernelIsaFromString(std::string_view name) {
  for (KernelIsa isa : {KernelIsa::kBaseline, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
    if (name == ToString(isa)) return isa;
  }
  throw std::invalid_argument("unknown kernel instruction set '" + std::string(name) +
                              "' (expected baseline, avx2 or avx512)");
}

bool KernelIsaSupported(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::kBaseline:
      return true;
    case KernelIsa::kAvx2:
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
    case KernelIsa::kAvx512:
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq");
#else
      return false;
#endif
  }
  return false;
}

KernelIsa BestKernelIsa() {
  if (KernelIsaSupported(KernelIsa::kAvx512)) return KernelIsa::kAvx512;
  if (KernelIsaSupported(KernelIsa::kAvx2)) return KernelIsa::kAvx2;
  return KernelIsa::kBaseline;
}

namespace {

KernelIsa ChooseKernelIsa() {
  const char* env = std::getenv("LODE_KERNEL_ISA");
  if (env == nullptr || *env == '\0' || std::string_view(env) == "auto") return BestKernelIsa();
  try {
    const KernelIsa isa = KernelIsaFromString(env);
    if (KernelIsaSupported(isa)) return isa;
    std::fprintf(stderr, "lode: LODE_KERNEL_ISA=%s is not supported here; using %s\n", env,
                 std::string(ToString(BestKernelIsa())).c_str());
  } catch (const std::invalid_argument&) {
    std::fprintf(stderr,
                 "lode: LODE_KERNEL_ISA=%s is unknown (baseline, avx2, avx512, auto); using %s\n",
                 env, std::string(ToString(BestKernelIsa())).c_str());
  }
  return BestKernelIsa();
}

}  // namespace

KernelIsa GetKernelIsa() {
  static const KernelIsa kIsa = ChooseKernelIsa();
  return kIsa;
}

}  // namespace lode::constitutive
