// Python bindings of lode::calibration: dataset validation (the package turns the validated
// file into NumPy arrays or a pandas DataFrame, python/lode/__init__.py) and the fit.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/constitutive/model_file.hpp"

namespace py = pybind11;

namespace lode::python {
namespace {

using namespace lode::calibration;

std::vector<EnvelopeKind> Kinds(const std::vector<std::string>& names) {
  std::vector<EnvelopeKind> kinds;
  for (const auto& n : names) kinds.push_back(constitutive::EnvelopeKindFromString(n));
  return kinds;
}

const SurfaceFit& SurfaceOf(const FitReport& r, const std::string& kind) {
  const SurfaceFit* s = r.Surface(constitutive::EnvelopeKindFromString(kind));
  if (s == nullptr) throw py::key_error("no surface fit for model '" + kind + "'");
  if (!s->ok) throw py::value_error("the " + kind + " surface fit failed: " + s->error);
  return *s;
}

}  // namespace

void BindCalibration(py::module_& m) {
  py::register_exception<DatasetError>(m, "DatasetError", PyExc_ValueError);
  py::register_exception<FitError>(m, "FitError", PyExc_ValueError);

  py::class_<Dataset>(m, "ValidatedDataset",
                      "a dataset CSV read and validated by lode (rows, failed rows, header)")
      .def_readonly("path", &Dataset::path)
      .def_readonly("header", &Dataset::header)
      .def_property_readonly("rows", [](const Dataset& d) { return d.rows.size(); })
      .def_property_readonly("failed_rows", [](const Dataset& d) { return d.failed.size(); })
      .def_property_readonly(
          "sidecar_command",
          [](const Dataset& d) { return d.sidecar ? d.sidecar->command : std::string(); })
      .def_property_readonly("mu_s_values", [](const Dataset& d) { return DistinctMuS(d); });
  m.def(
      "validate_dataset",
      [](const std::string& path, bool require_sidecar) {
        DatasetLoadOptions o;
        o.require_sidecar = require_sidecar;
        return LoadDataset(path, o);
      },
      py::arg("path"), py::arg("require_sidecar") = true,
      "read and validate a dataset CSV and its sidecar (raises DatasetError naming "
      "file:line:column)");
  m.def("sidecar_path", &SidecarPath, py::arg("csv_path"));

  py::class_<FitReport>(m, "FitReport", "result of lode.fit (the content of `lode fit`)")
      .def_readonly("rows", &FitReport::rows)
      .def_readonly("mu_s", &FitReport::mu_s)
      .def_property_readonly("ranking",
                             [](const FitReport& r) {
                               std::vector<std::string> out;
                               for (auto k : r.ranking) out.emplace_back(ToString(k));
                               return out;
                             })
      .def_readonly("warnings", &FitReport::warnings)
      .def("brief", &FitReport::BriefReport, "the table `lode fit` prints")
      .def("full", &FitReport::FullReport, "every number, as Markdown")
      .def("to_json", &FitReport::ToJson, "machine-readable report (JSON text)")
      .def(
          "surface_parameters",
          [](const FitReport& r, const std::string& kind) {
            py::dict d;
            for (const auto& p : SurfaceOf(r, kind).estimate.parameters) {
              d[py::str(p.name)] = py::make_tuple(p.value, p.standard_error);
            }
            return d;
          },
          py::arg("kind"), "{name: (value, standard error)} of one model's surface")
      .def(
          "surface_warnings",
          [](const FitReport& r, const std::string& kind) {
            std::vector<std::pair<std::string, std::string>> out;
            for (const auto& w : SurfaceOf(r, kind).estimate.warnings) {
              out.emplace_back(std::string(ToString(w.kind)), w.message);
            }
            return out;
          },
          py::arg("kind"),
          "[(warning kind, message), ...] of one model's surface fit (at_bound, "
          "high_correlation, large_relative_stderr, chi2_too_low, chi2_too_high, not_converged, "
          "no_covariance, ill_posed; docs/calibration.md)")
      .def(
          "surface_well_posed",
          [](const FitReport& r, const std::string& kind) {
            std::vector<std::pair<double, double>> out;
            for (const auto& range : SurfaceOf(r, kind).well_posed) {
              out.emplace_back(range.min, range.max);
            }
            return out;
          },
          py::arg("kind"),
          "[(I_min, I_max), ...] where the surface's TXC, pure-shear and TXE sections are all "
          "well-posed (Barker et al. 2015)")
      .def(
          "surface_rate_law",
          [](const FitReport& r, const std::string& kind) {
            return std::string(constitutive::ToString(SurfaceOf(r, kind).law));
          },
          py::arg("kind"), "the I-law of one model's surface: 'power' or 'jop'")
      .def(
          "rms_error",
          [](const FitReport& r, const std::string& kind) {
            return SurfaceOf(r, kind).misfit.rms_error;
          },
          py::arg("kind"))
      .def(
          "model_json",
          [](const FitReport& r, const std::string& kind, const std::string& command) {
            return ModelFileJson(SurfaceOf(r, kind), r, command);
          },
          py::arg("kind"), py::arg("command") = "python: lode.fit",
          "model file text (lode.model) of one surface, with provenance")
      .def(
          "model",
          [](const FitReport& r, const std::string& kind) {
            return constitutive::ParseModelJson(ModelFileJson(SurfaceOf(r, kind), r, "python"));
          },
          py::arg("kind"), "the fitted model as a lode.MaterialModel");

  m.def(
      "fit",
      [](const std::string& path, const std::vector<std::string>& models,
         const std::string& protocol, double mu_s, bool require_sidecar,
         const std::string& rate_law, const std::string& criterion, double well_posed_min,
         double well_posed_max) {
        DatasetLoadOptions lo;
        lo.require_sidecar = require_sidecar;
        Dataset d = LoadDataset(path, lo);
        const std::vector<double> mus = DistinctMuS(d);
        if (mu_s == mu_s) {
          d = FilterByMuS(d, mu_s);
        } else if (mus.size() > 1) {
          throw FitError("the dataset holds several mu_s; pass mu_s=");
        }
        FitOptions o;
        o.models = Kinds(models);
        o.protocol = FitProtocolFromString(protocol);
        if (rate_law == "auto") {
          o.surface_law_by_criterion = true;
        } else {
          o.surface_rate_law = constitutive::RateLawKindFromString(rate_law);
        }
        o.criterion = InformationCriterionFromString(criterion);
        if (well_posed_min != 0.0 || well_posed_max != 0.0) {
          if (!(well_posed_min > 0.0 && well_posed_max > well_posed_min)) {
            throw py::value_error("well_posed_min/well_posed_max: need 0 < min < max");
          }
          o.well_posed_min = well_posed_min;
          o.well_posed_max = well_posed_max;
        }
        std::string error;
        if (!o.IsValid(&error)) throw py::value_error(error);
        py::gil_scoped_release release;
        FitReport r = Fit(d, o);
        return r;
      },
      py::arg("dataset"),
      py::arg("models") = std::vector<std::string>{"dp", "mc", "ww", "mn", "ld"},
      py::arg("protocol") = "least-squares",
      py::arg("mu_s") = std::numeric_limits<double>::quiet_NaN(), py::arg("require_sidecar") = true,
      py::arg("rate_law") = "power", py::arg("criterion") = "aic", py::arg("well_posed_min") = 0.0,
      py::arg("well_posed_max") = 0.0,
      "fit the rate law and the envelope surfaces to a dataset CSV (as `lode fit`; rate_law "
      "'power', 'jop' or 'auto', criterion 'aic' or 'bic', well_posed_min/max as "
      "--well-posed-min/--well-posed-max)");
}

}  // namespace lode::python
