// Chains of points for continuation (continuation.hpp).
#include "lode/sweep/continuation.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "lode/constitutive/file_io.hpp"

namespace lode::sweep {

Continuation ParseContinuation(const std::string& name) {
  if (name == "none") return Continuation::kNone;
  if (name == "descending-inertial-number") return Continuation::kDescendingInertialNumber;
  throw std::invalid_argument("unknown continuation policy '" + name +
                              "' (none or descending-inertial-number)");
}

const char* ContinuationName(Continuation policy) {
  return policy == Continuation::kNone ? "none" : "descending-inertial-number";
}

std::vector<std::optional<std::size_t>> ContinuationPredecessors(
    const std::vector<SweepPoint>& points, Continuation policy) {
  std::vector<std::optional<std::size_t>> pred(points.size());
  if (policy == Continuation::kNone) return pred;
  // A chain is the points whose keys differ only in I (PointKey's tolerant comparison of
  // mu_s and the flow type's own equality define "equal"): grouped by the key with I zeroed,
  // then ordered by I within each group.
  std::map<PointKey, std::vector<std::size_t>> chains;
  for (std::size_t i = 0; i < points.size(); ++i) {
    PointKey k = points[i].Key();
    k.inertial_number = 0.0;
    chains[k].push_back(i);
  }
  for (auto& chain : chains) {
    std::vector<std::size_t>& members = chain.second;
    std::sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) {
      return points[a].inertial_number > points[b].inertial_number;
    });
    for (std::size_t m = 1; m < members.size(); ++m) pred[members[m]] = members[m - 1];
  }
  return pred;
}

std::filesystem::path FinalStatePath(const std::filesystem::path& work, const SweepPoint& point) {
  return work / point.id / "final.state";
}

std::string ChooseStartState(const std::filesystem::path& work, const SweepPoint& point,
                             const SweepPoint& predecessor, bool predecessor_ok,
                             const std::filesystem::path& checkpoint, std::string* note) {
  namespace fs = std::filesystem;
  note->clear();
  const fs::path marker = work / point.id / "fresh-start";
  const fs::path state = FinalStatePath(work, predecessor);
  if (fs::exists(marker)) {
    *note = "continues its fresh start (" + marker.string() + ")";
    return "";
  }
  if (predecessor_ok && fs::exists(state)) return state.string();
  // Its checkpoint was made from the predecessor's state (no marker): resume it as such.
  if (fs::exists(checkpoint)) return state.string();
  *note = predecessor_ok
              ? "starts fresh: " + predecessor.id + " left no final state (" + state.string() + ")"
              : "starts fresh: " + predecessor.id + " failed";
  fs::create_directories(marker.parent_path());
  io::WriteFileAtomic(marker.string(), *note + "\n");
  return "";
}

}  // namespace lode::sweep
