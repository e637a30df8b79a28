#pragma once
// Batched evaluation of the contact law (contact_law.hpp) over up to kContactBatch touching
// pairs at once: the pair loop (force_pass.cpp) gathers each touching pair's inputs into a
// ContactBatch (structure of arrays), one call evaluates them all, and the loop then
// accumulates the forces in the original pair order. Evaluating several contacts side by side
// lets the square roots and divisions of different contacts overlap (scalar) or share one
// vector instruction (AVX2, 4 contacts per instruction), and takes the Coulomb-cap branch out
// of the pair loop (a vector select instead).
//
// Every instruction set gives the same bits as EvaluateContact: each lane performs the IEEE
// operations of the scalar law in the same order, without contraction (contact_batch.cpp is
// compiled with -ffp-contract=off) and without reassociation; square roots and divisions are
// correctly rounded in every width. The set is chosen once per process by
// lode::constitutive::GetKernelIsa() (environment variable LODE_KERNEL_ISA: baseline, avx2,
// avx512, auto); avx512 runs the AVX2 kernel (no 8-wide kernel yet).

#include "contact_law.hpp"

#include "lode/constitutive/kernel_isa.hpp"

namespace lode::dem::detail {

inline constexpr int kContactBatch = 32;  // a multiple of 4 (the AVX2 width)

// Inputs and outputs of one batch; entry k < n is one touching pair, in pair-list order.
struct alignas(32) ContactBatch {
  // Inputs: r_ij and |r_ij|^2, radii, masses, v_i - v_j (peculiar), spins, history.
  alignas(32) double dx[kContactBatch], dy[kContactBatch], dz[kContactBatch];
  alignas(32) double rsq[kContactBatch];
  alignas(32) double radi[kContactBatch], radj[kContactBatch];
  alignas(32) double mi[kContactBatch], mj[kContactBatch];
  alignas(32) double cx[kContactBatch], cy[kContactBatch], cz[kContactBatch];
  alignas(32) double wix[kContactBatch], wiy[kContactBatch], wiz[kContactBatch];
  alignas(32) double wjx[kContactBatch], wjy[kContactBatch], wjz[kContactBatch];
  // History: read, and overwritten with the updated value (friction only).
  alignas(32) double s0[kContactBatch], s1[kContactBatch], s2[kContactBatch];
  // Outputs: force on i, torque factors (PairForce), overlap R_i + R_j - |r|.
  alignas(32) double fx[kContactBatch], fy[kContactBatch], fz[kContactBatch];
  alignas(32) double tor1[kContactBatch], tor2[kContactBatch], tor3[kContactBatch];
  alignas(32) double overlap[kContactBatch];
  // Book-keeping of the pair loop (not read by the evaluators).
  int pair[kContactBatch], first[kContactBatch], second[kContactBatch];
  int n = 0;
};

// Evaluates entries 0..n-1 of b. l: velocity gradient, row-major (full mode only).
using ContactBatchFn = void (*)(const ContactCoefficients& k, const double* l, ContactBatch& b);

// The evaluator for this specialisation and instruction set (baseline: scalar EvaluateContact
// per entry; avx2 and avx512: the AVX2 kernel where compiled in, else the scalar one).
ContactBatchFn SelectContactBatch(bool friction, bool full, bool update,
                                  constitutive::KernelIsa isa);

}  // namespace lode::dem::detail
