// Fuzz targets of lode's readers (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "lode/calibration/dataset.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/dem/checkpoint.hpp"
#include "lode/dem/lammps_data.hpp"
#include "lode/sweep/config.hpp"
#include "lode/sweep/lammps.hpp"

namespace lode::fuzz {
namespace {

[[noreturn]] void Finding(const char* target, const std::string& what) {
  std::fprintf(stderr, "fuzz finding in %s: %s\n", target, what.substr(0, 2000).c_str());
  std::abort();
}

// A refusal must name the input first ("NAME: ..." or "NAME:LINE: ...").
void ExpectNamed(const char* target, const std::string& name, const std::string& what) {
  if (what.rfind(name + ":", 0) != 0) Finding(target, "message does not name the input: " + what);
  if (what.size() > 2000) Finding(target, "message longer than 2000 characters");
}

void DatasetCsv(std::string_view input) {
  const std::string name = "input.csv";
  try {
    (void)calibration::ParseDatasetCsv(input, name);
  } catch (const calibration::DatasetError& e) {
    ExpectNamed("dataset_csv", name, e.what());
  }
}

void Sidecar(std::string_view input) {
  const std::string name = "input.json";
  try {
    (void)calibration::ParseDatasetSidecar(input, name);
  } catch (const calibration::DatasetError& e) {
    ExpectNamed("sidecar", name, e.what());
  }
}

void ModelFile(std::string_view input) {
  std::optional<constitutive::MaterialModel> model;
  try {
    model.emplace(constitutive::ParseModelJson(input));
  } catch (const constitutive::ModelFileError&) {
    return;  // refused: the field path is the message's first part
  }
  // Round trip: what was accepted is written and accepted again.
  try {
    const std::string again = constitutive::ToJson(*model);
    (void)constitutive::ParseModelJson(again);
  } catch (const std::exception& e) {
    Finding("model_file", std::string("round trip failed: ") + e.what());
  }
}

void LammpsData(std::string_view input) {
  const std::string name = "input.data";
  for (bool wrap : {false, true}) {
    dem::LammpsReadOptions o;
    o.wrap_atoms = wrap;
    try {
      const dem::LammpsData d = dem::ParseLammpsData(std::string(input), name, o);
      if (d.particles.Size() * 14 > input.size()) Finding("lammps_data", "more atoms than bytes");
    } catch (const std::runtime_error& e) {
      ExpectNamed("lammps_data", name, e.what());
    }
  }
}

void Checkpoint(std::string_view input) {
  const std::string name = "input.ckpt";
  const std::string identity = "format=test\nmu_s=0.1\n";
  // 1. The raw input as a checkpoint file: refused with a named reason, or opened.
  try {
    dem::CheckpointReader r = dem::OpenCheckpoint(std::string(input), identity, name);
    while (r.Remaining() > 0) (void)r.GetString();
  } catch (const dem::CheckpointError& e) {
    ExpectNamed("checkpoint", name, e.what());
  }
  // 2. The input sealed as a payload opens again, bit for bit, and its payload is walked with
  //    the reader's bounded primitives.
  const std::string sealed = dem::SealCheckpoint(identity, std::string(input));
  try {
    dem::CheckpointReader r = dem::OpenCheckpoint(sealed, identity, name);
    if (r.Remaining() != input.size()) Finding("checkpoint", "sealed payload changed size");
    while (r.Remaining() > 0) {
      switch (r.GetU64() % 4) {
        case 0:
          (void)r.GetString();
          break;
        case 1:
          (void)r.GetCount(8);
          break;
        case 2:
          (void)r.GetDouble();
          break;
        default:
          (void)r.GetBool();
          break;
      }
    }
  } catch (const dem::CheckpointError& e) {
    ExpectNamed("checkpoint", name, e.what());
  }
  // 3. A checkpoint of another run is refused.
  try {
    (void)dem::OpenCheckpoint(sealed, identity + "x", name);
    Finding("checkpoint", "identity mismatch accepted");
  } catch (const dem::CheckpointError& e) {
    ExpectNamed("checkpoint", name, e.what());
  }
}

void SweepConfig(std::string_view input) {
  // Through the file reader, as `lode sweep --config` reads it.
  static const std::string kPath = [] {
    const char* shm = std::getenv("LODE_FUZZ_TMP");
    return std::string(shm ? shm : "/tmp") + "/lode_fuzz_sweep_config." +
           std::to_string(::getpid()) + ".json";
  }();
  io::WriteFileAtomic(kPath, input);
  try {
    const sweep::SweepConfig c = sweep::LoadSweepConfig(kPath);
    const auto points = sweep::ExpandGrid(c);
    if (points.empty()) Finding("sweep_config", "accepted config with an empty grid");
  } catch (const std::invalid_argument& e) {
    ExpectNamed("sweep_config", kPath, e.what());
  }
}

// A LAMMPS log of an exported deck, through the file reader as `lode lammps import` reads it.
// A refusal names the log; an accepted log gives a row that a dataset holds and gives back: its
// CSV line, with the header of its extra columns, parses again as one row.
void LammpsLog(std::string_view input) {
  static const std::string kPath = [] {
    const char* shm = std::getenv("LODE_FUZZ_TMP");
    return std::string(shm ? shm : "/tmp") + "/lode_fuzz_lammps_log." + std::to_string(::getpid()) +
           ".lammps";
  }();
  io::WriteFileAtomic(kPath, input);
  std::optional<calibration::DatasetRow> row;
  try {
    row.emplace(sweep::ImportLammpsLog(kPath));
  } catch (const std::runtime_error& e) {
    ExpectNamed("lammps_log", kPath, e.what());
    return;
  }
  std::vector<std::string> extras;
  for (const auto& [column, value] : row->extra) extras.push_back(column);
  const std::string csv =
      calibration::FormatDatasetHeader(extras) + calibration::FormatDatasetRow(*row, extras);
  try {
    const calibration::Dataset d = calibration::ParseDatasetCsv(csv, "imported.csv");
    if (d.rows.size() != 1) Finding("lammps_log", "imported row is not one dataset row");
  } catch (const calibration::DatasetError& e) {
    Finding("lammps_log", std::string("imported row is not a valid dataset row: ") + e.what());
  }
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> kTargets = {
      {"dataset_csv", DatasetCsv}, {"sidecar", Sidecar},       {"model_file", ModelFile},
      {"lammps_data", LammpsData}, {"checkpoint", Checkpoint}, {"sweep_config", SweepConfig},
      {"lammps_log", LammpsLog},
  };
  return kTargets;
}

}  // namespace lode::fuzz
