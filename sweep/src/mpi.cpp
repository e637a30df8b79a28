// MPI for a sweep (mpi.hpp). Without MPI (LODE_ENABLE_MPI off or Open MPI not found) every
// entry point says so.
#include "mpi.hpp"

#include <stdexcept>
#include <string>

#ifdef LODE_HAVE_MPI
#include <mpi.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>
#endif

namespace lode::sweep {

#ifdef LODE_HAVE_MPI

namespace {

constexpr int kTagRequest = 1;
constexpr int kTagAssign = 2;
constexpr int kTagResult = 3;

std::string RecvString(int source, int tag, int* from) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (from) *from = st.MPI_SOURCE;
  return s;
}

void SendString(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

std::string BcastString(std::string s) {
  long long n = static_cast<long long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  s.resize(static_cast<std::size_t>(n));
  MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return s;
}

}  // namespace

struct MpiSweep::State {
  int rank = 0;
  int size = 1;
  bool owns = false;
  bool told_workers = false;
  int workers_done = 0;
  std::size_t outstanding = 0;
};

bool MpiAvailable() {
  return true;
}

MpiSweep::MpiSweep() : state_(std::make_unique<State>()) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    state_->owns = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &state_->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &state_->size);
}

MpiSweep::~MpiSweep() {
  if (state_->rank == 0 && !state_->told_workers) BcastString("0");
  if (state_->owns) MPI_Finalize();
}

int MpiSweep::Rank() const {
  return state_->rank;
}
int MpiSweep::Size() const {
  return state_->size;
}

SweepSummary MpiSweep::RunWorker(const SweepConfig& config, const std::vector<SweepPoint>& points,
                                 const PointRunnerOptions& runner_options, int jobs) {
  SweepSummary summary;
  summary.points = points.size();
  const std::int64_t checkpoint_every = std::stoll(BcastString(""));
  state_->told_workers = true;
  if (checkpoint_every <= 0) return summary;  // rank 0 stopped (dry run or an error)
  PointRunner runner(runner_options);
  std::map<std::size_t, SweepPoint> by_index;
  for (const auto& p : points) by_index[p.index] = p;
  bool more = true;
  while (more || runner.Count() > 0) {
    while (more && runner.Count() < static_cast<std::size_t>(jobs)) {
      SendString("", 0, kTagRequest);
      long long idx = -1;
      MPI_Recv(&idx, 1, MPI_LONG_LONG, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (idx < 0) {
        more = false;
      } else {
        const SweepPoint& p = by_index.at(static_cast<std::size_t>(idx));
        const auto dir = runner_options.work / p.id;
        runner.Start(
            p, PointRunOptions(config, p, (dir / "checkpoint.bin").string(), checkpoint_every));
      }
    }
    for (const auto& f : runner.Poll()) {
      nlohmann::json m = {{"index", f.index},
                          {"ok", f.ok},
                          {"record", f.record_text},
                          {"error", f.error},
                          {"wall_seconds", f.wall_seconds}};
      SendString(m.dump(), 0, kTagResult);
      ++(f.ok ? summary.completed : summary.failed);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return summary;
}

void MpiSweep::StartWorkers(std::int64_t checkpoint_every) {
  BcastString(std::to_string(checkpoint_every));
  state_->told_workers = true;
}

std::vector<PointResult> MpiSweep::Serve(std::vector<SweepPoint>& queue,
                                         std::map<std::size_t, double>* remote_started,
                                         double now) {
  std::vector<PointResult> results;
  int flag = 0;
  MPI_Status st;
  while (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), flag) {
    if (st.MPI_TAG == kTagRequest) {
      int from = 0;
      RecvString(st.MPI_SOURCE, kTagRequest, &from);
      long long idx = -1;
      if (!queue.empty()) {
        idx = static_cast<long long>(queue.back().index);
        (*remote_started)[queue.back().index] = now;
        queue.pop_back();
        ++state_->outstanding;
      } else {
        ++state_->workers_done;
      }
      MPI_Send(&idx, 1, MPI_LONG_LONG, from, kTagAssign, MPI_COMM_WORLD);
    } else if (st.MPI_TAG == kTagResult) {
      const auto m = nlohmann::json::parse(RecvString(st.MPI_SOURCE, kTagResult, nullptr));
      PointResult f;
      f.index = m.at("index").get<std::size_t>();
      f.ok = m.at("ok").get<bool>();
      f.record_text = m.at("record").get<std::string>();
      f.error = m.at("error").get<std::string>();
      f.wall_seconds = m.at("wall_seconds").get<double>();
      results.push_back(std::move(f));
      --state_->outstanding;
    } else {
      throw std::runtime_error("unexpected MPI message tag " + std::to_string(st.MPI_TAG));
    }
  }
  return results;
}

bool MpiSweep::AllWorkersDone() const {
  return state_->outstanding == 0 && state_->workers_done == state_->size - 1;
}

#else  // no MPI

struct MpiSweep::State {};

namespace {
[[noreturn]] void NoMpi() {
  throw std::invalid_argument("--mpi: this lode was built without MPI (LODE_ENABLE_MPI)");
}
}  // namespace

bool MpiAvailable() {
  return false;
}
MpiSweep::MpiSweep() {
  NoMpi();
}
MpiSweep::~MpiSweep() = default;
int MpiSweep::Rank() const {
  return 0;
}
int MpiSweep::Size() const {
  return 1;
}
SweepSummary MpiSweep::RunWorker(const SweepConfig&, const std::vector<SweepPoint>&,
                                 const PointRunnerOptions&, int) {
  NoMpi();
}
void MpiSweep::StartWorkers(std::int64_t) {
  NoMpi();
}
std::vector<PointResult> MpiSweep::Serve(std::vector<SweepPoint>&, std::map<std::size_t, double>*,
                                         double) {
  NoMpi();
}
bool MpiSweep::AllWorkersDone() const {
  return true;
}

#endif

}  // namespace lode::sweep
