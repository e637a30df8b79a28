// Run-time choice of the blocked kernels' instruction set (kernel_isa.hpp).
#include "lode/constitutive/kernel_isa.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace lode::constitutive {

std::string_view to_string(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::baseline:
      return "baseline";
    case KernelIsa::avx2:
      return "avx2";
    case KernelIsa::avx512:
      return "avx512";
  }
  return "?";
}

KernelIsa kernel_isa_from_string(std::string_view name) {
  for (KernelIsa isa : {KernelIsa::baseline, KernelIsa::avx2, KernelIsa::avx512}) {
    if (name == to_string(isa)) return isa;
  }
  throw std::invalid_argument("unknown kernel instruction set '" + std::string(name) +
                              "' (expected baseline, avx2 or avx512)");
}

bool kernel_isa_supported(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::baseline:
      return true;
    case KernelIsa::avx2:
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
    case KernelIsa::avx512:
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq");
#else
      return false;
#endif
  }
  return false;
}

KernelIsa best_kernel_isa() {
  if (kernel_isa_supported(KernelIsa::avx512)) return KernelIsa::avx512;
  if (kernel_isa_supported(KernelIsa::avx2)) return KernelIsa::avx2;
  return KernelIsa::baseline;
}

namespace {

KernelIsa choose_kernel_isa() {
  const char* env = std::getenv("LODE_KERNEL_ISA");
  if (env == nullptr || *env == '\0' || std::string_view(env) == "auto") return best_kernel_isa();
  try {
    const KernelIsa isa = kernel_isa_from_string(env);
    if (kernel_isa_supported(isa)) return isa;
    std::fprintf(stderr, "lode: LODE_KERNEL_ISA=%s is not supported here; using %s\n", env,
                 std::string(to_string(best_kernel_isa())).c_str());
  } catch (const std::invalid_argument&) {
    std::fprintf(stderr,
                 "lode: LODE_KERNEL_ISA=%s is unknown (baseline, avx2, avx512, auto); using %s\n",
                 env, std::string(to_string(best_kernel_isa())).c_str());
  }
  return best_kernel_isa();
}

}  // namespace

KernelIsa kernel_isa() {
  static const KernelIsa isa = choose_kernel_isa();
  return isa;
}

}  // namespace lode::constitutive
