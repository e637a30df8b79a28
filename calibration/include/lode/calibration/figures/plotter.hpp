#pragma once
// Runs tools/plot.py, the renderer of the figure specifications (figure_spec.hpp), with a Python
// that has matplotlib (Debian's python3-matplotlib).

#include <string>
#include <vector>

#include "lode/calibration/figures/figure_spec.hpp"

namespace lode::calibration::figures {

struct PlotterOptions {
  std::string python = "/usr/bin/python3";  // Debian's interpreter (has python3-matplotlib)
  std::string script;                       // plot.py; empty: FindPlotScript()
};

// tools/plot.py: $LODE_PLOT_SCRIPT, else next to the executable (../share/lode/plot.py, plot.py),
// else the source tree this binary was built from. Throws std::runtime_error if none exists.
std::string FindPlotScript();

// Writes the spec to spec_path and runs the plotter on it. Throws std::runtime_error with
// plot.py's message (and the install command when matplotlib is missing, exit 3).
void RunPlotter(const std::vector<FigureSpec>& figures, const std::string& out_dir,
                const std::string& format, const std::string& spec_path,
                const PlotterOptions& options);

// True when `python` can import matplotlib (used to give a clear message early).
bool PlotterAvailable(const PlotterOptions& options, std::string* why);

}  // namespace lode::calibration::figures
