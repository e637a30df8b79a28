#pragma once
// Figure specifications for tools/plot.py (issue 7): the library does the physics (dataset,
// fitted models, the three-fold symmetry of the deviatoric plane, study_figures.hpp) and
// describes each figure as data; plot.py only draws it (plotter.hpp runs it). The JSON layout
// is documented at the top of tools/plot.py.

#include <optional>
#include <string>
#include <vector>

namespace lode::calibration::figures {

struct FigureSeries {
  std::string label;             // legend entry; empty: no entry
  std::string style = "points";  // "points" | "line" | "band" | "key" (legend text only)
  std::vector<double> x, y;
  std::vector<double> yerr;  // points only; empty: no error bars
  std::vector<double> y2;    // band only: upper edge
  // line only: a shaded band from y_lo to y_hi around the curve (the 1σ band of a fitted model,
  // bands.hpp), one pair per point; empty: no band.
  std::vector<double> y_lo, y_hi;
  std::string color;       // matplotlib colour ("C0", "0.3", ...); empty: by group
  std::string marker;      // points only; empty: plot.py's cycle
  std::string linestyle;   // line only ("-", "--", ":", "-."); empty: solid
  bool open = false;       // points: hollow markers (mirror images, secondary data)
  bool connect = false;    // points: thin line through the points
  double linewidth = 0.0;  // 0: plot.py's default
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

}  // namespace lode::calibration::figures
