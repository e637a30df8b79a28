// The compiled part of the Python module `lode` (imported as lode._lode; python/lode/__init__.py
// re-exports it and adds the NumPy/pandas conveniences). docs/python.md describes the API.
#include <pybind11/pybind11.h>

#include <string>

#include "bindings.hpp"
#include "lode/constitutive/version.hpp"

PYBIND11_MODULE(_lode, m) {
  m.doc() = "lode: DEM-calibrated mu(I, theta) rheology (compiled core; use the package `lode`)";
  m.def(
      "version", [] { return std::string(lode::Version()); }, "code version of the library");
  m.def(
      "conventions", [] { return std::string(lode::Conventions()); },
      "units, signs and angle conventions of every lode file (docs/conventions.md)");
  lode::python::BindConstitutive(m);
#ifdef LODE_PYTHON_WITH_CALIBRATION
  lode::python::BindCalibration(m);
#endif
#ifdef LODE_PYTHON_WITH_DEM
  lode::python::BindDem(m);
#endif
}
