#pragma once
// Figure specifications for tools/plot.py (issue 7). `lode plot` does the physics (dataset,
// fitted models, the three-fold symmetry of the deviatoric plane) and describes each figure as
// data; plot.py only draws it. The JSON layout is documented at the top of tools/plot.py.

#include <optional>
#include <string>
#include <vector>

namespace lode::tools {

struct FigureSeries {
  std::string label;             // legend entry; empty: no entry
  std::string style = "points";  // "points" | "line" | "band"
  std::vector<double> x, y;
  std::vector<double> yerr;  // points only; empty: no error bars
  std::vector<double> y2;    // band only: upper edge
  std::string color;         // matplotlib colour ("C0", "0.3", ...); empty: by group
  std::string marker;        // points only; empty: plot.py's cycle
  std::string linestyle;     // line only ("-", "--", ":", "-."); empty: solid
  bool open = false;         // points: hollow markers (mirror images, secondary data)
  bool connect = false;      // points: thin line through the points
  double linewidth = 0.0;    // 0: plot.py's default
};

struct FigureSpec {
  std::string name;         // file stem
  std::string kind = "xy";  // "xy" | "polar" (x = polar angle in radians from TXC, y = radius)
  std::string title;
  std::string xlabel, ylabel;
  std::string xscale;           // "" | "log"
  std::string note;             // small grey text at the bottom (provenance, conventions)
  std::string legend = "best";  // matplotlib loc, or "below" (under the axes, outside)
  int legend_ncol = 1;
  std::optional<std::pair<double, double>> xlim, ylim;
  std::optional<double> hline;
  std::vector<std::pair<double, std::string>> xticks;  // explicit ticks with labels
  std::vector<FigureSeries> series;
};

// JSON text of {"out_dir", "format", "figures": [...]}.
std::string FigureSpecJson(const std::vector<FigureSpec>& figures, const std::string& out_dir,
                           const std::string& format);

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

}  // namespace lode::tools
