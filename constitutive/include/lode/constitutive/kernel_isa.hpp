#pragma once
// Instruction set of the blocked kernels behind the batched APIs (TensorialLaw::EvaluateBatch,
// TensorialLaw::Evaluate, RheologyModel::EvaluateN and Evaluate).
//
// The kernels are compiled once per instruction set into the same library and chosen at run
// time, so one binary runs everywhere and uses the widest vectors the CPU has. Every choice
// gives the same bits: the kernels are compiled without floating-point contraction (no FMA)
// and without reassociation, and each vector lane performs the IEEE operations of the scalar
// code in the same order (square roots and divisions are correctly rounded in every width).
// tests/constitutive/test_kernel_isa.cpp checks this on every set the machine supports.
//
//   enum class KernelIsa {kBaseline, kAvx2, kAvx512}   "baseline", "avx2", "avx512"
//     baseline: the build's default target (SSE2 pairs on x86-64, the compiler's choice
//     elsewhere); avx2: 4 doubles per vector; avx512: 8 (AVX-512F/VL/DQ). avx2 and avx512
//     exist only in x86-64 builds with GCC or Clang.
//   KernelIsaSupported(isa)    compiled in and supported by this CPU.
//   BestKernelIsa()            the widest supported set.
//   GetKernelIsa()             the set in use: BestKernelIsa(), unless the environment
//                              variable LODE_KERNEL_ISA (baseline, avx2, avx512 or auto) names
//                              another supported one when first asked (an unknown or
//                              unsupported name is ignored, with a one-line warning on stderr).
//   KernelIsaFromString(name)  throws std::invalid_argument for an unknown name.

#include <string_view>

namespace lode::constitutive {

enum class KernelIsa { kBaseline, kAvx2, kAvx512 };

std::string_view ToString(KernelIsa isa);
KernelIsa KernelIsaFromString(std::string_view name);
bool KernelIsaSupported(KernelIsa isa);
KernelIsa BestKernelIsa();
KernelIsa GetKernelIsa();

}  // namespace lode::constitutive
