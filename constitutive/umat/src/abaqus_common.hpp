#pragma once
// Internal to liblode_umat.so: what the Abaqus-style entry points (umat.cpp: umat_, vumat.cpp:
// vumat_) share — PROPS layout 1, the per-process model cache and the once-per-message report.
//
// PROPS layout 1 (NPROPS >= 3; umat.cpp's header has the full table):
//   PROPS(1) layout version 1, PROPS(2) model slot k >= 0 ($LODE_UMAT_MODEL or
//   $LODE_UMAT_MODEL_<k>), PROPS(3) bulk modulus K >= 0, PROPS(4) / PROPS(5) optional grain
//   diameter / density overriding the model file's (0 = the file's).
#include <memory>
#include <string>

#include "linking_kernel.hpp"

namespace lode::abaqus {

inline constexpr int kPropsLayout = 1;

// Prints "lode <who>: <message>" on stderr, each distinct message once per process (a solver
// calls the entry points millions of times; at most 64 distinct messages).
void ReportOnce(const std::string& message, const char* who = "umat");

// Why PROPS is refused (layout, slot, bulk modulus), or "" when it is usable.
std::string CheckProps(const double* props, int nprops);

struct CachedModel {
  std::shared_ptr<const linking::LinkedModel> model;
  std::string error;  // why there is no model
};

// The model of a checked PROPS: one LinkedModel per (slot, grain diameter, grain density),
// loaded on first use and shared by all threads (lookups take a mutex; the model itself is
// immutable and used without locking).
CachedModel FindModel(const double* props, int nprops);

}  // namespace lode::abaqus
