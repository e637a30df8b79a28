// Python bindings of lode::constitutive: envelopes, the rate law, the tensorial law (single
// point and batched over NumPy arrays without copies) and model files.
//
// Batched evaluation (TensorialLaw.evaluate): the input arrays must be float64 and C-contiguous
// (rate (n, 3, 3) or (n, 9), pressure (n,)); they are read in place, never copied, and a wrong
// dtype or layout is a TypeError that says how to convert. Outputs are NumPy arrays that
// evaluate_batch writes directly (allocated here, or passed in through `out`); no copy is made
// afterwards. The GIL is released during the evaluation.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/tensorial.hpp"
#include "lode/constitutive/uncertainty.hpp"
#include "lode/constitutive/well_posedness.hpp"

namespace py = pybind11;

namespace lode::python {
namespace {

using namespace lode::constitutive;
using CArray = py::array_t<double, py::array::c_style>;

// A float64 C-contiguous array viewed in place (no copy), with its leading dimension checked.
CArray InPlace(const py::handle& obj, const char* name) {
  if (!py::isinstance<CArray>(obj)) {
    throw py::type_error(std::string(name) +
                         " must be a C-contiguous float64 NumPy array (lode reads it in place; "
                         "convert with numpy.ascontiguousarray(x, dtype=numpy.float64))");
  }
  return py::reinterpret_borrow<CArray>(obj);
}

// Number of points of a rate array shaped (n, 3, 3) or (n, 9).
std::size_t RatePoints(const CArray& rate) {
  if (rate.ndim() == 3 && rate.shape(1) == 3 && rate.shape(2) == 3) return rate.shape(0);
  if (rate.ndim() == 2 && rate.shape(1) == 9) return rate.shape(0);
  throw py::value_error("rate must have shape (n, 3, 3) or (n, 9)");
}

// The output array `key`: out[key] if given (checked: float64, C-contiguous, writeable, the
// right size), else a new array of `shape`.
py::array Output(const py::dict& out, const char* key, const std::vector<py::ssize_t>& shape,
                 bool is_int) {
  py::ssize_t size = 1;
  for (auto s : shape) size *= s;
  if (out.contains(key)) {
    py::array a = py::reinterpret_borrow<py::array>(out[key]);
    const bool type_ok = is_int ? py::isinstance<py::array_t<std::int32_t, py::array::c_style>>(a)
                                : py::isinstance<CArray>(a);
    if (!type_ok) {
      throw py::type_error(std::string("out['") + key + "'] must be a C-contiguous " +
                           (is_int ? "int32" : "float64") + " array");
    }
    if (!a.writeable()) throw py::value_error(std::string("out['") + key + "'] is read-only");
    if (a.size() != size) {
      throw py::value_error(std::string("out['") + key + "'] has " + std::to_string(a.size()) +
                            " elements, " + std::to_string(size) + " needed");
    }
    return a;
  }
  if (is_int) return py::array_t<std::int32_t>(shape);
  return py::array_t<double>(shape);
}

// The out key of ε̇_S = √J2(dev D): "strain_rate_magnitude", as in `lode eval` JSON. The
// name before it, "shear_rate" (which in a run record or dataset means γ̇ of simple shear), is
// still read for one release with a DeprecationWarning.
const char* StrainRateMagnitudeKey(const py::dict& out) {
  if (out.contains("strain_rate_magnitude") || !out.contains("shear_rate"))
    return "strain_rate_magnitude";
  if (PyErr_WarnEx(PyExc_DeprecationWarning,
                   "out['shear_rate'] is deprecated: pass out['strain_rate_magnitude'] (the "
                   "strain-rate magnitude eps_S; 'shear_rate' means gamma-dot in run records)",
                   1) != 0)
    throw py::error_already_set();
  return "shear_rate";
}

double* Data(py::array& a) {
  return static_cast<double*>(a.mutable_data());
}

py::dict EvaluateBatch(const TensorialLaw& law, const py::handle& rate_obj,
                       const py::handle& pressure_obj, bool tangent, bool mandel,
                       bool dstress_dpressure, const py::object& out_obj) {
  const CArray rate = InPlace(rate_obj, "rate");
  const CArray pressure = InPlace(pressure_obj, "pressure");
  const std::size_t n = RatePoints(rate);
  if (pressure.ndim() != 1 || static_cast<std::size_t>(pressure.shape(0)) != n) {
    throw py::value_error("pressure must have shape (n,) with n = " + std::to_string(n));
  }
  const py::dict out = out_obj.is_none() ? py::dict() : py::dict(out_obj);
  const auto ns = static_cast<py::ssize_t>(n);
  py::dict result;
  BatchOutput o;
  py::array stress = Output(out, "stress", {ns, 3, 3}, false);
  o.stress = Data(stress);
  result["stress"] = stress;
  if (tangent) {
    py::array t = Output(out, "tangent", {ns, 9, 9}, false);
    o.tangent = Data(t);
    result["tangent"] = t;
  }
  if (mandel) {
    py::array t = Output(out, "tangent_mandel", {ns, 6, 6}, false);
    o.tangent_mandel = Data(t);
    result["tangent_mandel"] = t;
  }
  if (dstress_dpressure) {
    py::array t = Output(out, "dstress_dpressure", {ns, 3, 3}, false);
    o.dstress_dpressure = Data(t);
    result["dstress_dpressure"] = t;
  }
  py::array inertial = Output(out, "inertial_number", {ns}, false);
  py::array mu = Output(out, "mu", {ns}, false);
  py::array theta_d = Output(out, "lode_angle_rate", {ns}, false);
  py::array theta_s = Output(out, "lode_angle_stress", {ns}, false);
  py::array eps_s = Output(out, StrainRateMagnitudeKey(out), {ns}, false);
  py::array status = Output(out, "status", {ns}, true);
  o.inertial_number = Data(inertial);
  o.mu = Data(mu);
  o.lode_angle_rate = Data(theta_d);
  o.lode_angle_stress = Data(theta_s);
  o.shear_rate = Data(eps_s);
  static_assert(sizeof(PointStatus) == sizeof(std::int32_t));
  o.status = static_cast<PointStatus*>(status.mutable_data());
  result["inertial_number"] = inertial;
  result["mu"] = mu;
  result["lode_angle_rate"] = theta_d;
  result["lode_angle_stress"] = theta_s;
  result["strain_rate_magnitude"] = eps_s;
  result["shear_rate"] = eps_s;  // deprecated alias, the same array (docs/python.md)
  result["status"] = status;
  std::size_t errors = 0;
  {
    py::gil_scoped_release release;
    errors = law.EvaluateBatch(n, rate.data(), pressure.data(), o);
  }
  result["errors"] = errors;
  return result;
}

py::dict EvaluatePoint(const TensorialLaw& law, const Mat3& rate, double pressure) {
  Tangent9 tangent;
  Mat3 dtdp;
  const PointResult r = law.Evaluate(rate, pressure, &tangent, &dtdp);
  py::dict d;
  d["stress"] = r.stress;
  d["tangent"] = tangent;
  d["dstress_dpressure"] = dtdp;
  d["inertial_number"] = r.inertial_number;
  d["mu"] = r.mu;
  d["lode_angle_rate"] = r.lode_angle_rate;
  d["lode_angle_stress"] = r.lode_angle_stress;
  d["strain_rate_magnitude"] = r.shear_rate;
  d["shear_rate"] = r.shear_rate;  // deprecated alias (docs/python.md)
  d["status"] = std::string(ToString(r.status));
  return d;
}

}  // namespace

void BindConstitutive(py::module_& m) {
  py::register_exception<ModelFileError>(m, "ModelFileError", PyExc_ValueError);

  py::class_<Envelope>(m, "Envelope",
                       "Stress envelope mu(theta) at fixed inertial number: dp, mc, ww, mn, ld "
                       "(docs/constitutive.md). Angles in radians.")
      .def_static("drucker_prager", &Envelope::DruckerPrager, py::arg("mu_txc"))
      .def_static("mohr_coulomb", &Envelope::MohrCoulomb, py::arg("sin_phi"))
      .def_static("matsuoka_nakai", &Envelope::MatsuokaNakai, py::arg("sin_phi"))
      .def_static("lade_duncan", &Envelope::LadeDuncan, py::arg("sin_phi"))
      .def_static("willam_warnke", &Envelope::WillamWarnke, py::arg("mu_txc"), py::arg("psi"))
      .def_static(
          "from_mu_txc",
          [](const std::string& kind, double mu_txc, double psi) {
            return Envelope::FromMuTxc(EnvelopeKindFromString(kind), mu_txc, psi);
          },
          py::arg("kind"), py::arg("mu_txc"),
          py::arg("psi") = std::numeric_limits<double>::quiet_NaN(),
          "the source's fit protocol: kind 'dp' | 'mc' | 'ww' | 'mn' | 'ld' (psi for ww only)")
      .def_property_readonly("kind",
                             [](const Envelope& e) { return std::string(ToString(e.Kind())); })
      .def_property_readonly("mu_txc", &Envelope::MuTxc)
      .def_property_readonly("mu_txe", &Envelope::MuTxe)
      .def_property_readonly("psi", &Envelope::Psi)
      .def_property_readonly("sin_phi", &Envelope::SinPhi)
      .def_property_readonly("plane_strain_mu", &Envelope::PlaneStrainMu)
      .def("mu", py::vectorize([](const Envelope* e, double theta) { return e->Mu(theta); }),
           py::arg("theta"), "mu at the Lode angle theta (radians, clamped to [-pi/6, pi/6])")
      .def("mu_x", py::vectorize([](const Envelope* e, double x) { return e->MuX(x); }),
           py::arg("x"), "mu at x = sin 3 theta")
      .def("dmu_dtheta",
           py::vectorize([](const Envelope* e, double theta) { return e->DmuDtheta(theta); }),
           py::arg("theta"))
      .def("yield_function", &Envelope::YieldFunction, py::arg("stress"),
           "F(T) = sigma_S - mu(theta) P for a 3x3 stress, tension positive")
      .def("__repr__", [](const Envelope& e) {
        return "<lode.Envelope " + std::string(ToString(e.Kind())) +
               " mu_txc=" + std::to_string(e.MuTxc()) + " psi=" + std::to_string(e.Psi()) + ">";
      });

  py::class_<PowerLaw>(m, "PowerLaw", "mu = mu_c + A I^alpha")
      .def(py::init([](double mu_c, double a, double alpha) {
             PowerLaw p{mu_c, a, alpha};
             std::string error;
             if (!p.IsValid(&error)) throw py::value_error(error);
             return p;
           }),
           py::arg("mu_c"), py::arg("A"), py::arg("alpha"))
      .def_readonly("mu_c", &PowerLaw::mu_c)
      .def_readonly("A", &PowerLaw::a)
      .def_readonly("alpha", &PowerLaw::alpha)
      .def("mu", py::vectorize([](const PowerLaw* p, double i) { return p->Mu(i); }),
           py::arg("inertial_number"))
      .def("inertial_number",
           py::vectorize([](const PowerLaw* p, double mu) { return p->InertialNumber(mu); }),
           py::arg("mu"));

  py::class_<JopLaw>(m, "JopLaw",
                     "mu = mu_1 + (mu_2 - mu_1)/(1 + I_0/I) (Jop, Forterre & Pouliquen 2006)")
      .def(py::init([](double mu_1, double mu_2, double i_0) {
             JopLaw j{mu_1, mu_2, i_0};
             std::string error;
             if (!j.IsValid(&error)) throw py::value_error(error);
             return j;
           }),
           py::arg("mu_1"), py::arg("mu_2"), py::arg("I_0"))
      .def_readonly("mu_1", &JopLaw::mu_1)
      .def_readonly("mu_2", &JopLaw::mu_2)
      .def_readonly("I_0", &JopLaw::i_0)
      .def("mu", py::vectorize([](const JopLaw* j, double i) { return j->Mu(i); }),
           py::arg("inertial_number"))
      .def("inertial_number",
           py::vectorize([](const JopLaw* j, double mu) { return j->InertialNumber(mu); }),
           py::arg("mu"));

  py::class_<RheologyModel>(m, "RheologyModel",
                            "mu(I, theta): an envelope whose parameters follow power laws (or "
                            "Jop laws) in I")
      .def_static(
          "separable",
          [](const std::string& kind, const PowerLaw& txc) {
            return RheologyModel::Separable(EnvelopeKindFromString(kind), txc);
          },
          py::arg("kind"), py::arg("mu_txc"))
      .def_static("separable_willam_warnke", &RheologyModel::SeparableWillamWarnke,
                  py::arg("mu_txc"), py::arg("mu_txe"))
      .def_static(
          "separable_jop",
          [](const std::string& kind, const JopLaw& txc) {
            return RheologyModel::SeparableJop(EnvelopeKindFromString(kind), txc);
          },
          py::arg("kind"), py::arg("mu_txc"))
      .def_static("separable_willam_warnke_jop", &RheologyModel::SeparableWillamWarnkeJop,
                  py::arg("mu_txc"), py::arg("mu_txe"))
      .def_property_readonly(
          "rate_law",
          [](const RheologyModel& r) { return std::string(ToString(r.GetRateLawKind())); },
          "the I-law of a separable model: 'power' or 'jop'")
      .def_property_readonly("form",
                             [](const RheologyModel& r) { return std::string(ToString(r.Form())); })
      .def_property_readonly(
          "envelope_kind",
          [](const RheologyModel& r) { return std::string(ToString(r.GetEnvelopeKind())); })
      .def("mu", py::vectorize([](const RheologyModel* r, double i, double theta) {
             return r->Mu(i, theta);
           }),
           py::arg("inertial_number"), py::arg("theta"), "mu(I, theta), theta in radians")
      .def("inertial_number", py::vectorize([](const RheologyModel* r, double mu, double theta) {
             return r->InertialNumber(mu, std::sin(3.0 * theta));
           }),
           py::arg("mu"), py::arg("theta"), "the I >= 0 with mu(I, theta) = mu (0: no flow)")
      .def("envelope_at", &RheologyModel::EnvelopeAt, py::arg("inertial_number"))
      .def(
          "well_posed_ranges",
          [](const RheologyModel& r, double theta, double i_lo, double i_hi) {
            const double x = std::sin(3.0 * theta);
            MuOfI law = [&r, x](double i, double* mu, double* i_dmu_di) {
              const RheologyPoint p = r.Evaluate(i, x);
              *mu = p.mu;
              *i_dmu_di = p.i_dmu_di;
            };
            if (!(i_lo > 0.0 && i_hi > i_lo)) throw py::value_error("need 0 < i_min < i_max");
            std::vector<std::pair<double, double>> out;
            for (const auto& range : WellPosedRanges(law, i_lo, i_hi)) {
              out.emplace_back(range.min, range.max);
            }
            return out;
          },
          py::arg("theta"), py::arg("i_min") = 1e-6, py::arg("i_max") = 10.0,
          "the intervals [(I_min, I_max), ...] of I in [i_min, i_max] where mu(I) at the Lode "
          "angle theta is well-posed by the criterion of Barker et al. (2015) "
          "(docs/calibration.md)");
  m.def("barker_discriminant", &BarkerDiscriminant, py::arg("mu"), py::arg("i_dmu_di"),
        "4 c^2 - 4 c + mu^2 (1 - c/2)^2 with c = I mu'/mu: negative where well-posed");

  py::class_<TensorialOptions>(m, "TensorialOptions", "options of the tensorial law")
      .def(py::init<>())
      .def_readwrite("grain_diameter", &TensorialOptions::grain_diameter)
      .def_readwrite("grain_density", &TensorialOptions::grain_density)
      .def_property(
          "regularisation",
          [](const TensorialOptions& o) { return std::string(ToString(o.regularisation)); },
          [](TensorialOptions& o, const std::string& v) {
            o.regularisation = RegularisationFromString(v);
          })
      .def_readwrite("reference_rate", &TensorialOptions::reference_rate)
      .def_property(
          "lode_map", [](const TensorialOptions& o) { return std::string(ToString(o.lode_map)); },
          [](TensorialOptions& o, const std::string& v) { o.lode_map = LodeMapFromString(v); })
      .def_readwrite("lode_map_kappa", &TensorialOptions::lode_map_kappa)
      .def_readwrite("max_inertial_number", &TensorialOptions::max_inertial_number)
      .def_readwrite("tension_cutoff", &TensorialOptions::tension_cutoff);

  py::class_<TensorialLaw>(m, "TensorialLaw",
                           "T = -P 1 + mu(I, theta) P d/|d| (docs/constitutive.md); immutable")
      .def(py::init<RheologyModel, TensorialOptions>(), py::arg("rheology"),
           py::arg("options") = TensorialOptions{})
      .def_property_readonly("rheology", &TensorialLaw::Rheology)
      .def_property_readonly("options", &TensorialLaw::Options)
      .def("evaluate", &EvaluateBatch, py::arg("rate"), py::arg("pressure"),
           py::arg("tangent") = false, py::arg("mandel") = false,
           py::arg("dstress_dpressure") = false, py::arg("out") = py::none(),
           "Batched law over n points. rate: float64 C-contiguous (n, 3, 3) or (n, 9) (only "
           "sym(rate) is used, so a velocity gradient may be passed); pressure: float64 (n,). "
           "Read in place, never copied. Returns a dict of arrays: stress (n, 3, 3), tangent "
           "(n, 9, 9) if tangent, tangent_mandel (n, 6, 6) if mandel, dstress_dpressure "
           "(n, 3, 3), inertial_number, mu, lode_angle_rate, lode_angle_stress, "
           "strain_rate_magnitude (n,; eps_S = sqrt(J2(dev D))), status (int32, < 0 = error) "
           "and errors (count); shear_rate is a deprecated alias of strain_rate_magnitude. out: "
           "optional dict of preallocated arrays under the same keys, written in place and "
           "returned.")
      .def("evaluate_point", &EvaluatePoint, py::arg("rate"), py::arg("pressure"),
           "One point (3x3 rate, P): stress, 9x9 tangent, dstress_dpressure, I, mu, angles, "
           "strain_rate_magnitude (shear_rate: deprecated alias), status name");

  py::class_<MaterialModel>(m, "MaterialModel", "a model file (schema lode.model)")
      .def_readonly("name", &MaterialModel::name)
      .def_readonly("rheology", &MaterialModel::rheology)
      .def_readonly("tensorial", &MaterialModel::tensorial)
      .def_readonly("units", &MaterialModel::units)
      .def_readonly("provenance_json", &MaterialModel::provenance_json)
      .def("law", &MakeTensorialLaw, "the tensorial law of this model")
      .def_property_readonly(
          "covariance",
          [](const MaterialModel& mm) -> py::object {
            if (mm.covariance.Empty()) return py::none();
            const std::size_t n = mm.covariance.parameters.size();
            py::array_t<double> c({n, n});
            auto v = c.mutable_unchecked<2>();
            for (std::size_t i = 0; i < n; ++i) {
              for (std::size_t k = 0; k < n; ++k) {
                v(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k)) =
                    mm.covariance.matrix[i * n + k];
              }
            }
            py::dict d;
            d["parameters"] = mm.covariance.parameters;
            d["matrix"] = c;
            py::object out = std::move(d);
            return out;
          },
          "the parameter covariance of the model file ({'parameters': [names], 'matrix': "
          "(n, n) array}) or None when the file has none")
      .def(
          "uncertainty",
          [](const MaterialModel& mm, double inertial_number, double theta) {
            if (mm.covariance.Empty()) {
              throw py::value_error(
                  "the model file has no parameter_covariance (lode fit writes it)");
            }
            const MuWithUncertainty u =
                MuUncertainty(mm.rheology, mm.covariance, inertial_number, theta);
            return py::make_tuple(u.mu, u.stddev);
          },
          py::arg("inertial_number"), py::arg("theta"),
          "(mu, 1-sigma of mu) at (I, theta) by the delta method from the model file's "
          "parameter covariance (as `lode eval --uncertainty` and lode_mu_uncertainty)")
      .def(
          "to_json", [](const MaterialModel& mm) { return ToJson(mm); }, "the model file text");
  m.def("load_model", &LoadModelFile, py::arg("path"), "read a model file (lode.model JSON)");
  m.def(
      "parse_model", [](const std::string& text) { return ParseModelJson(text); }, py::arg("text"),
      "parse model file text");
}

}  // namespace lode::python
