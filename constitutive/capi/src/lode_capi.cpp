// C ABI of lode (lode/lode.h): thin layout conversion around linking::LinkedModel. Every entry
// point is noexcept and catches everything: no C++ exception crosses into C or Fortran
// (docs/reference/fem_interfaces.md §1.3, MGIS's status struct with a per-thread message).
#include "lode/lode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "linking_kernel.hpp"
#include "lode/constitutive/batch_memory.hpp"
#include "lode/constitutive/uncertainty.hpp"
#include "lode/constitutive/version.hpp"

struct lode_model {
  std::unique_ptr<lode::linking::LinkedModel> model;
};

namespace {

using lode::linking::LinkedModel;
using lode::linking::Mat3;
using lode::linking::Vec6;

// The per-thread message buffer of lode_status.message.
std::string& ThreadMessage() {
  thread_local std::string message;
  return message;
}

lode_status MakeStatus(int code, std::string message) {
  std::string& buffer = ThreadMessage();
  buffer = std::move(message);
  return lode_status{code, buffer.c_str()};
}

lode_status OkStatus() {
  return MakeStatus(LODE_OK, "ok");
}

template <typename F>
lode_status Guarded(F&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return MakeStatus(LODE_ERROR_INTERNAL, "out of memory");
  } catch (const std::exception& e) {
    return MakeStatus(LODE_ERROR_INTERNAL, std::string("internal error: ") + e.what());
  } catch (...) {
    return MakeStatus(LODE_ERROR_INTERNAL, "internal error: unknown exception");
  }
}

lode_status Create(lode_model** out, bool from_file, const char* text) {
  if (out == nullptr)
    return MakeStatus(LODE_ERROR_INVALID_ARGUMENT, "model output pointer is NULL");
  *out = nullptr;
  if (text == nullptr) {
    return MakeStatus(LODE_ERROR_INVALID_ARGUMENT,
                      from_file ? "model file path is NULL" : "model JSON text is NULL");
  }
  std::unique_ptr<LinkedModel> model;
  try {
    model = from_file ? LinkedModel::FromFile(text) : LinkedModel::FromJson(text);
  } catch (const std::bad_alloc&) {
    return MakeStatus(LODE_ERROR_INTERNAL, "out of memory");
  } catch (const std::exception& e) {
    const std::string what = e.what();
    // FromFile reports unreadable files with this prefix; everything else is the content.
    const bool io = from_file && what.rfind("cannot read", 0) == 0;
    return MakeStatus(io ? LODE_ERROR_IO : LODE_ERROR_MODEL, what);
  }
  auto* handle = new lode_model{std::move(model)};
  *out = handle;
  return OkStatus();
}

// Shared body of the rate and increment forms. `scale` converts the kinematic input into D
// (1 for L, 1/dt for a strain increment) and the tangent back (dT/dX = scale dT/dD).
lode_status Update(const lode_model* model, size_t n, double dt, const double* input,
                   bool input_is_gradient, double bulk_modulus, double* pressure, double* stress,
                   double* tangent, int* point_status, double* dt_factor) {
  if (dt_factor != nullptr) *dt_factor = 1.0;
  if (model == nullptr || model->model == nullptr) {
    return MakeStatus(LODE_ERROR_INVALID_ARGUMENT, "model handle is NULL");
  }
  if (n > 0 && (input == nullptr || pressure == nullptr || stress == nullptr)) {
    return MakeStatus(LODE_ERROR_INVALID_ARGUMENT,
                      "kinematics, pressure and stress arrays must not be NULL");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    return MakeStatus(LODE_ERROR_INVALID_ARGUMENT,
                      "dt must be finite and > 0, got " + std::to_string(dt));
  }
  if (!(bulk_modulus >= 0.0) || !std::isfinite(bulk_modulus)) {
    return MakeStatus(LODE_ERROR_INVALID_ARGUMENT,
                      "bulk_modulus must be finite and >= 0, got " + std::to_string(bulk_modulus));
  }
  const double scale = input_is_gradient ? 1.0 : 1.0 / dt;
  // In chunks through LinkedModel::UpdateArrays (n = 1 too: one code path, so one call of n
  // points and n calls of one give the same bits). A velocity gradient is already the 9n
  // row-major rate UpdateArrays reads (it uses the symmetric part); a Mandel strain increment
  // is converted to D = increment / dt first.
  constexpr size_t kChunk = 256;
  double d[9 * kChunk];  // (18 KB on the stack: no allocation per call)
  size_t failed = 0;
  std::string first_error;
  for (size_t b = 0; b < n; b += kChunk) {
    const size_t m = std::min(kChunk, n - b);
    const double* rate = input + 9 * b;
    if (!input_is_gradient) {
      for (size_t k = 0; k < m; ++k) {
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d + 9 * k) =
            lode::linking::FromMandel(Eigen::Map<const Vec6>(input + 6 * (b + k))) * scale;
      }
      rate = d;
    }
    size_t first = 0;
    std::string why;
    const size_t f = model->model->UpdateArrays(
        m, rate, dt, bulk_modulus, pressure + b, stress + 6 * b,
        tangent != nullptr ? tangent + 36 * b : nullptr, scale,
        point_status != nullptr ? point_status + b : nullptr, &first, &why);
    if (f > 0 && failed == 0) first_error = "point " + std::to_string(b + first) + ": " + why;
    failed += f;
  }
  if (failed > 0) {
    if (dt_factor != nullptr) *dt_factor = 0.5;
    return MakeStatus(LODE_ERROR_POINT, std::to_string(failed) + " of " + std::to_string(n) +
                                            " points failed; first: " + first_error);
  }
  return OkStatus();
}

}  // namespace

extern "C" {

int lode_abi_version(void) {
  return LODE_ABI_VERSION;
}

const char* lode_version(void) {
  // version() views a string literal: NUL-terminated static storage.
  return lode::Version().data();
}

void* lode_batch_alloc(size_t bytes) {
  try {
    return lode::constitutive::AllocateBatchMemory(bytes);
  } catch (...) {  // std::bad_alloc: no exception crosses the C ABI
    return nullptr;
  }
}

void lode_batch_free(void* p) {
  lode::constitutive::FreeBatchMemory(p);
}

lode_status lode_model_create_from_file(const char* path, lode_model** model) {
  return Guarded([&] { return Create(model, true, path); });
}

lode_status lode_model_create_from_string(const char* json, lode_model** model) {
  return Guarded([&] { return Create(model, false, json); });
}

void lode_model_destroy(lode_model* model) {
  delete model;
}

const char* lode_model_description(const lode_model* model) {
  if (model == nullptr || model->model == nullptr) return "(null lode_model)";
  return model->model->Description().c_str();
}

lode_status lode_update_rate(const lode_model* model, size_t n, double dt,
                             const double* velocity_gradient, double bulk_modulus, double* pressure,
                             double* stress, double* tangent, int* point_status,
                             double* dt_factor) {
  return Guarded([&] {
    return Update(model, n, dt, velocity_gradient, true, bulk_modulus, pressure, stress, tangent,
                  point_status, dt_factor);
  });
}

lode_status lode_update_increment(const lode_model* model, size_t n, double dt,
                                  const double* strain_increment, double bulk_modulus,
                                  double* pressure, double* stress, double* tangent,
                                  int* point_status, double* dt_factor) {
  return Guarded([&] {
    return Update(model, n, dt, strain_increment, false, bulk_modulus, pressure, stress, tangent,
                  point_status, dt_factor);
  });
}

lode_status lode_mu_uncertainty(const lode_model* model, double inertial_number, double lode_angle,
                                double* mu, double* mu_stddev) {
  return Guarded([&] {
    if (model == nullptr || model->model == nullptr) {
      return MakeStatus(LODE_ERROR_INVALID_ARGUMENT, "model handle is NULL");
    }
    if (mu == nullptr) return MakeStatus(LODE_ERROR_INVALID_ARGUMENT, "mu must not be NULL");
    if (!std::isfinite(inertial_number) || inertial_number < 0.0 || !std::isfinite(lode_angle)) {
      return MakeStatus(LODE_ERROR_INVALID_ARGUMENT,
                        "inertial_number must be finite and >= 0, lode_angle finite");
    }
    const auto& m = model->model->Material();
    if (m.covariance.Empty()) {
      return MakeStatus(LODE_ERROR_MODEL,
                        "the model file has no parameter_covariance (lode fit writes it)");
    }
    const auto u =
        lode::constitutive::MuUncertainty(m.rheology, m.covariance, inertial_number, lode_angle);
    *mu = u.mu;
    if (mu_stddev != nullptr) *mu_stddev = u.stddev;
    return OkStatus();
  });
}

lode_status lode_effective_viscosity(const lode_model* model, size_t n, const double* strain_rate,
                                     const double* pressure, double* viscosity, int* point_status) {
  return Guarded([&] {
    if (model == nullptr || model->model == nullptr) {
      return MakeStatus(LODE_ERROR_INVALID_ARGUMENT, "model handle is NULL");
    }
    if (n > 0 && (strain_rate == nullptr || pressure == nullptr || viscosity == nullptr)) {
      return MakeStatus(LODE_ERROR_INVALID_ARGUMENT,
                        "strain_rate, pressure and viscosity arrays must not be NULL");
    }
    size_t failed = 0;
    std::string first_error;
    for (size_t i = 0; i < n; ++i) {
      const Mat3 d = lode::linking::FromMandel(Eigen::Map<const Vec6>(strain_rate + 6 * i));
      try {
        viscosity[i] = model->model->EffectiveViscosity(d, pressure[i]);
        if (point_status != nullptr) point_status[i] = LODE_POINT_OK;
      } catch (const std::exception& e) {
        if (point_status != nullptr) point_status[i] = LODE_POINT_FAILED;
        if (failed++ == 0) first_error = "point " + std::to_string(i) + ": " + e.what();
      }
    }
    if (failed > 0) {
      return MakeStatus(LODE_ERROR_POINT, std::to_string(failed) + " of " + std::to_string(n) +
                                              " points failed; first: " + first_error);
    }
    return OkStatus();
  });
}

}  // extern "C"
