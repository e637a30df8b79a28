#pragma once
// Continuation in a sweep: a point may start from the final state of another point of the same
// sweep instead of a fresh random packing (`lode dem run --from-state`, docs/accuracy.md
// "Continuation"). The policy "descending-inertial-number" chains the points of equal mu_s,
// flow type and seed by I, highest first: each point but the first of its chain starts from the
// final state of the point at the next-higher I, so that its transient is a change of rate on a
// packing already at the target pressure rather than the jamming of a random gas.
//
// A continued point waits until its predecessor has ended. Its predecessor writes its final
// state to <work>/<id>/final.state (removed once every successor has ended, unless checkpoints
// are kept). A point whose predecessor failed, or whose predecessor's state is gone (a sweep
// resumed on another machine from a dataset without its work folder), starts fresh; the log
// says so and its row's `continued_from` is empty. Every run's own protocol floors still apply.
// A point resumed from its own checkpoint resumes bit-identically, continued or not.
//
// Shards and MPI split the chains among processes that share no work folder: continuation is a
// single-process sweep's policy (RunSweep refuses the combination).

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lode/sweep/config.hpp"

namespace lode::sweep {

enum class Continuation { kNone, kDescendingInertialNumber };

// "none" / "descending-inertial-number"; throws std::invalid_argument for another name.
Continuation ParseContinuation(const std::string& name);
const char* ContinuationName(Continuation policy);

// For each point of `points` (by position), the position of the point it continues from, or
// nullopt: the point at the next-higher I with equal mu_s, flow type and seed under
// kDescendingInertialNumber, nothing under kNone.
std::vector<std::optional<std::size_t>> ContinuationPredecessors(
    const std::vector<SweepPoint>& points, Continuation policy);

// Where a point of the sweep with work folder `work` leaves its final state for its successor.
std::filesystem::path FinalStatePath(const std::filesystem::path& work, const SweepPoint& point);

// The state a continued `point` starts from: its predecessor's final state, or "" for a fresh
// start, with the reason in *note (empty when continued normally). `predecessor_ok`: the
// predecessor ended with a row (in the dataset or in this sweep). A fresh start is recorded in
// the point's folder (<work>/<id>/fresh-start), and a point that has a checkpoint keeps the
// choice its checkpoint was made with, so that a resumed run matches its checkpoint even after
// the predecessor's state has been removed or the predecessor has since succeeded.
std::string ChooseStartState(const std::filesystem::path& work, const SweepPoint& point,
                             const SweepPoint& predecessor, bool predecessor_ok,
                             const std::filesystem::path& checkpoint, std::string* note);

}  // namespace lode::sweep
