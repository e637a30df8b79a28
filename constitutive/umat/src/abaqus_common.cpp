// PROPS layout, model cache and reports shared by umat_ and vumat_ (abaqus_common.hpp).
#include "abaqus_common.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <tuple>
#include <utility>

namespace lode::abaqus {

void ReportOnce(const std::string& message, const char* who) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  if (seen.size() > 64 || !seen.insert(std::string(who) + message).second) return;
  std::fprintf(stderr, "lode %s: %s\n", who, message.c_str());
  std::fflush(stderr);
}

std::string CheckProps(const double* props, int nprops) {
  if (nprops < 3 || props[0] != kPropsLayout) {
    return "PROPS(1) must be the layout version 1 and NPROPS >= 3 (layout, model slot, bulk "
           "modulus), got NPROPS = " +
           std::to_string(nprops) +
           (nprops >= 1 ? ", PROPS(1) = " + std::to_string(props[0]) : std::string());
  }
  const double slot = props[1];
  if (!(slot >= 0.0) || slot > 1e6 || slot != std::floor(slot)) {
    return "PROPS(2) (model slot) must be an integer >= 0";
  }
  if (!(props[2] >= 0.0) || !std::isfinite(props[2])) {
    return "PROPS(3) (bulk modulus) must be finite and >= 0";
  }
  return std::string();
}

CachedModel FindModel(const double* props, int nprops) {
  const int slot = static_cast<int>(props[1]);
  const double grain_diameter = nprops >= 4 ? props[3] : 0.0;
  const double grain_density = nprops >= 5 ? props[4] : 0.0;
  static std::mutex mutex;
  static std::map<std::tuple<int, double, double>, CachedModel> cache;
  const auto key = std::make_tuple(slot, grain_diameter, grain_density);
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  CachedModel entry;
  const std::string var =
      slot == 0 ? std::string("LODE_UMAT_MODEL") : "LODE_UMAT_MODEL_" + std::to_string(slot);
  const char* path = std::getenv(var.c_str());
  if (path == nullptr || *path == '\0') {
    entry.error = "environment variable " + var +
                  " (model file of PROPS(2) = " + std::to_string(slot) + ") is not set";
  } else {
    try {
      constitutive::MaterialModel material = linking::LinkedModel::LoadMaterialModel(path);
      if (grain_diameter > 0.0) material.tensorial.grain_diameter = grain_diameter;
      if (grain_density > 0.0) material.tensorial.grain_density = grain_density;
      entry.model = std::make_shared<const linking::LinkedModel>(std::move(material));
    } catch (const std::exception& e) {
      entry.error = std::string("model file ") + path + ": " + e.what();
    }
  }
  cache.emplace(key, entry);
  return entry;
}

}  // namespace lode::abaqus
