#pragma once
// Particle snapshots for OVITO and ParaView (docs/dem_engine.md "Particle dumps"):
//   * LAMMPS dump text (one file, frames appended): ITEM: TIMESTEP / NUMBER OF ATOMS /
//     BOX BOUNDS xy xz yz pp pp pp / ATOMS id type diameter x y z vx vy vz omegax omegay
//     omegaz fx fy fz. The cell H is written as LAMMPS's upper-triangular box R (H = Q R,
//     vectors rotated by Q^T, positions wrapped into the box), the same frame as
//     WriteLammpsData, so a data file and the last dump frame of a run agree.
//   * VTK XML UnstructuredGrid (.vtu), one file per frame, STEM_<step>.vtu, and a ParaView
//     collection STEM.pvd listing them with their times: points are the particle centres in the
//     flow frame (vertex cells) with point data id, type, diameter, velocity, omega, force.
// Velocities are lab velocities v = c + L x (c: the engine's peculiar velocity). Units and
// signs: docs/conventions.md §1, §2. Each dump gets a JSON sidecar (DUMP.json for LAMMPS,
// STEM.json for VTU) with the command, code version, conventions and the column list.

#include "lode/dem/particles.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lode::dem {

enum class DumpFormat { kLammps, kVtu };

// "lammps" | "vtu"; nullopt otherwise.
std::optional<DumpFormat> ParseDumpFormat(std::string_view name);
// .vtu (or .pvd) -> kVtu, anything else -> kLammps.
DumpFormat DumpFormatForPath(const std::string& path);

class ParticleDumpWriter {
 public:
  // Opens (truncates) the dump. `command` is recorded in the sidecar. Throws
  // std::runtime_error if the file cannot be written.
  ParticleDumpWriter(std::string path, DumpFormat format, std::string command);

  // Appends one frame at `step` (time = step dt). Throws std::runtime_error on I/O failure.
  void Write(std::int64_t step, double time, const Particles& particles,
             const Eigen::Matrix3d& cell, const Eigen::Matrix3d& velocity_gradient);
  // VTU: writes the .pvd collection; both: the JSON sidecar. Called by the destructor too
  // (where errors are swallowed); call it to see them.
  void Finish();
  ~ParticleDumpWriter();
  ParticleDumpWriter(const ParticleDumpWriter&) = delete;
  ParticleDumpWriter& operator=(const ParticleDumpWriter&) = delete;

  std::int64_t Frames() const { return static_cast<std::int64_t>(steps_.size()); }
  std::int64_t LastStep() const { return steps_.empty() ? -1 : steps_.back(); }
  // The files written so far (the dump, or every .vtu plus the .pvd after Finish).
  const std::vector<std::string>& Files() const { return files_; }

 private:
  void WriteLammpsFrame(std::int64_t step, const Particles& p, const Eigen::Matrix3d& cell,
                        const Eigen::Matrix3d& l);
  void WriteVtuFrame(std::int64_t step, double time, const Particles& p, const Eigen::Matrix3d& l);

  std::string path_;
  DumpFormat format_;
  std::string command_;
  std::ofstream lammps_;
  std::vector<std::int64_t> steps_;
  std::vector<double> times_;
  std::vector<std::string> files_;
  bool finished_ = false;
};

}  // namespace lode::dem
