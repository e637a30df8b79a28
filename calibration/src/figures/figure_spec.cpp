#include "lode/calibration/figures/figure_spec.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace lode::calibration::figures {
namespace {

using nlohmann::json;

// JSON has no NaN: a non-finite error bar is drawn as none (0), a non-finite point (or band
// edge) is dropped.
json SeriesJson(const FigureSeries& s) {
  json j;
  j["label"] = s.label;
  j["style"] = s.style;
  const bool band = !s.y_lo.empty() && !s.y_hi.empty();
  std::vector<double> x, y, yerr, y2, y_lo, y_hi;
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
    if (!s.y2.empty() && !std::isfinite(s.y2[i])) continue;
    if (band && !(std::isfinite(s.y_lo.at(i)) && std::isfinite(s.y_hi.at(i)))) continue;
    x.push_back(s.x[i]);
    y.push_back(s.y[i]);
    if (!s.yerr.empty()) yerr.push_back(std::isfinite(s.yerr[i]) ? s.yerr[i] : 0.0);
    if (!s.y2.empty()) y2.push_back(s.y2[i]);
    if (band) {
      y_lo.push_back(s.y_lo[i]);
      y_hi.push_back(s.y_hi[i]);
    }
  }
  j["x"] = x;
  j["y"] = y;
  if (!s.yerr.empty()) j["yerr"] = yerr;
  if (!s.y2.empty() || s.style == "band") j["y2"] = y2;  // a band key has no points
  if (band) {
    j["y_lo"] = y_lo;
    j["y_hi"] = y_hi;
  }
  if (!s.color.empty()) j["color"] = s.color;
  if (!s.marker.empty()) j["marker"] = s.marker;
  if (!s.linestyle.empty()) j["ls"] = s.linestyle;
  if (s.open) j["open"] = true;
  if (s.connect) j["connect"] = true;
  if (s.linewidth > 0) j["lw"] = s.linewidth;
  return j;
}

}  // namespace

std::string FigureSpecJson(const std::vector<FigureSpec>& figures, const std::string& out_dir,
                           const std::string& format) {
  json spec;
  spec["out_dir"] = out_dir;
  spec["format"] = format;
  spec["figures"] = json::array();
  for (const auto& f : figures) {
    json j;
    j["name"] = f.name;
    j["kind"] = f.kind;
    j["title"] = f.title;
    j["xlabel"] = f.xlabel;
    j["ylabel"] = f.ylabel;
    if (!f.xscale.empty()) j["xscale"] = f.xscale;
    if (!f.note.empty()) j["note"] = f.note;
    j["legend"] = f.legend;
    j["legend_ncol"] = f.legend_ncol;
    if (f.xlim) j["xlim"] = {f.xlim->first, f.xlim->second};
    if (f.ylim) j["ylim"] = {f.ylim->first, f.ylim->second};
    if (f.hline) j["hline"] = *f.hline;
    if (!f.xticks.empty()) {
      j["xticks"] = json::array();
      for (const auto& [v, label] : f.xticks) j["xticks"].push_back({v, label});
    }
    j["series"] = json::array();
    for (const auto& s : f.series) j["series"].push_back(SeriesJson(s));
    spec["figures"].push_back(std::move(j));
  }
  return spec.dump(1);
}

}  // namespace lode::calibration::figures
