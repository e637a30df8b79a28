// Python bindings of lode::dem: one steady-state run (lode.dem.run) from RunOptions, with its
// summary and the run record `lode dem run` writes.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.hpp"
#include "lode/constitutive/flow_type.hpp"
#include "lode/dem/fidelity.hpp"
#include "lode/dem/protocol.hpp"
#include "lode/dem/run_record.hpp"

namespace py = pybind11;

namespace lode::python {

void BindDem(py::module_& parent) {
  using namespace lode::dem;
  py::module_ m = parent.def_submodule("dem", "discrete-element runs (docs/dem_engine.md)");

  py::class_<Fidelity>(m, "Fidelity", "run-size knobs (a preset, then any override)")
      .def(py::init([](const std::string& preset) {
             const auto f = FidelityPreset(preset);
             if (!f) throw py::value_error("unknown fidelity preset '" + preset + "'");
             return *f;
           }),
           py::arg("preset") = "smoke")
      .def_readwrite("name", &Fidelity::name)
      .def_readwrite("particles", &Fidelity::particles)
      .def_readwrite("target_pressure", &Fidelity::target_pressure)
      .def_readwrite("timestep", &Fidelity::timestep)
      .def_readwrite("equilibration_strain", &Fidelity::equilibration_strain)
      .def_readwrite("equilibration_time", &Fidelity::equilibration_time)
      .def_readwrite("window_start", &Fidelity::window_start)
      .def_readwrite("window_end", &Fidelity::window_end)
      .def_readwrite("blocks", &Fidelity::blocks)
      .def_readwrite("sample_interval", &Fidelity::sample_interval)
      .def_readwrite("target_error_mu", &Fidelity::target_error_mu)
      .def_readwrite("target_error_theta_deg", &Fidelity::target_error_theta_deg)
      .def_readwrite("max_strain", &Fidelity::max_strain)
      .def_readwrite("detect_start", &Fidelity::detect_start);
  m.def("fidelity_presets", &FidelityPresetNames);

  py::class_<RunOptions>(m, "RunOptions",
                         "inputs of one steady-state run (dem/include/lode/dem/protocol.hpp)")
      .def(py::init<>())
      .def_property(
          "flow", [](const RunOptions& o) { return o.flow_name; },
          [](RunOptions& o, const std::string& flow) {
            std::string error;
            const auto parsed = lode::FlowType::Parse(
                flow, flow == "lode" ? std::optional<double>(o.flow.ThetaDeg()) : std::nullopt,
                &error);
            if (!parsed) throw py::value_error(error);
            o.flow = *parsed;
            o.flow_name = flow;
          },
          "simple-shear | lode (set theta_deg) | txc | pure-shear | txe")
      .def_property(
          "theta_deg", [](const RunOptions& o) { return o.flow.ThetaDeg(); },
          [](RunOptions& o, double theta_deg) {
            if (!o.flow.IsIrrotational())
              throw py::value_error(
                  "theta_deg needs an irrotational flow: set flow = 'lode' first");
            o.flow = lode::FlowType::Irrotational(theta_deg);
          },
          "Lode angle theta_D of an irrotational flow, degrees (-30 = TXC, +30 = TXE)")
      .def_readwrite("inertial_number", &RunOptions::inertial_number)
      .def_readwrite("mu_s", &RunOptions::mu_s)
      .def_readwrite("fidelity", &RunOptions::fidelity)
      .def_readwrite("seed", &RunOptions::seed)
      .def_readwrite("threads", &RunOptions::threads)
      .def_readwrite("skin", &RunOptions::skin)
      .def_readwrite("max_overlap", &RunOptions::max_overlap)
      .def_readwrite("progress_interval", &RunOptions::progress_interval)
      .def("is_valid",
           [](const RunOptions& o) {
             std::string error;
             const bool ok = o.IsValid(&error);
             return py::make_tuple(ok, error);
           })
      .def("strain_rate", &RunOptions::StrainRate);

  py::class_<RunSummary>(m, "RunSummary", "a steady-state point (angles in radians)")
      .def_readonly("strain_rate", &RunSummary::strain_rate,
                    "eps_S = sqrt(J2(dev D)), the record's strain_rate")
      .def_readonly("shear_rate", &RunSummary::shear_rate,
                    "gamma-dot of simple shear (= 2 eps_S), 0 for other flows; the record's "
                    "shear_rate")
      .def_readonly("target_pressure", &RunSummary::target_pressure)
      .def_readonly("particles", &RunSummary::particles)
      .def_readonly("stress", &RunSummary::stress)
      .def_readonly("stress_stderr", &RunSummary::stress_stderr)
      .def_readonly("pressure", &RunSummary::pressure)
      .def_readonly("pressure_stderr", &RunSummary::pressure_stderr)
      .def_readonly("mu", &RunSummary::mu)
      .def_readonly("mu_stderr", &RunSummary::mu_stderr)
      .def_readonly("inertial_number", &RunSummary::inertial_number)
      .def_readonly("lode_angle_stress", &RunSummary::lode_angle_stress)
      .def_readonly("lode_angle_rate", &RunSummary::lode_angle_rate)
      .def_readonly("volume_fraction", &RunSummary::volume_fraction)
      .def_readonly("coordination", &RunSummary::coordination)
      .def_readonly("steps", &RunSummary::steps)
      .def_readonly("wall_seconds", &RunSummary::wall_seconds)
      .def("brief", &RunSummary::BriefReport)
      .def("full", &RunSummary::FullReport);

  m.def(
      "run",
      [](const RunOptions& o, const std::function<void(double, double, double)>& progress) {
        std::string error;
        if (!o.IsValid(&error)) throw py::value_error(error);
        ProgressCallback cb;
        if (progress) {
          cb = [progress](const RunProgress& p) {
            py::gil_scoped_acquire acquire;
            progress(p.strain, p.mu, p.pressure);
          };
        }
        py::gil_scoped_release release;
        return RunSteadyState(o, cb);
      },
      py::arg("options"), py::arg("progress") = nullptr,
      "run the steady-state protocol (as `lode dem run`); progress(strain, mu, P) is called "
      "every options.progress_interval seconds");
  m.def(
      "record_json",
      [](const RunOptions& o, const RunSummary& s, const std::string& command) {
        return RunRecordJson(o, s, command);
      },
      py::arg("options"), py::arg("summary"), py::arg("command") = "python: lode.dem.run",
      "the JSON run record `lode dem run --out` writes");
}

}  // namespace lode::python
