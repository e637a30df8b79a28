// Particle snapshots in LAMMPS dump and VTK XML formats (see particle_dump.hpp).
#include "lode/dem/particle_dump.hpp"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::dem {
namespace {

// LAMMPS's box of a right-handed cell H: H = Q R, R upper triangular with positive diagonal.
struct LammpsBox {
  Eigen::Matrix3d q;  // rotation into the box frame is q^T
  Eigen::Matrix3d r;
};

LammpsBox BoxOf(const Eigen::Matrix3d& cell) {
  if (!(cell.determinant() > 0.0)) {
    throw std::invalid_argument("particle dump: cell must be right-handed (det H > 0)");
  }
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(cell);
  LammpsBox b;
  b.q = qr.householderQ();
  b.r = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int k = 0; k < 3; ++k) {
    if (b.r(k, k) < 0.0) {
      b.r.row(k) *= -1.0;
      b.q.col(k) *= -1.0;
    }
  }
  return b;
}

// Shortest text that reads back to the same double.
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string VtuPath(const std::string& path, std::int64_t step) {
  std::filesystem::path p(path);
  const std::string stem = (p.parent_path() / p.stem()).string();
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%09lld.vtu", static_cast<long long>(step));
  return stem + buf;
}

std::string StemPath(const std::string& path, const char* ext) {
  std::filesystem::path p(path);
  return ((p.parent_path() / p.stem()).string()) + ext;
}

constexpr const char* kColumns[] = {"id", "type",   "diameter", "x",      "y",  "z",  "vx", "vy",
                                    "vz", "omegax", "omegay",   "omegaz", "fx", "fy", "fz"};

}  // namespace

std::optional<DumpFormat> ParseDumpFormat(std::string_view name) {
  if (name == "lammps") return DumpFormat::kLammps;
  if (name == "vtu") return DumpFormat::kVtu;
  return std::nullopt;
}

DumpFormat DumpFormatForPath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return (ext == ".vtu" || ext == ".pvd") ? DumpFormat::kVtu : DumpFormat::kLammps;
}

ParticleDumpWriter::ParticleDumpWriter(std::string path, DumpFormat format, std::string command)
    : path_(std::move(path)), format_(format), command_(std::move(command)) {
  if (format_ == DumpFormat::kLammps) {
    lammps_.open(path_, std::ios::trunc);
    if (!lammps_) throw std::runtime_error("cannot write particle dump " + path_);
    files_.push_back(path_);
  }
}

ParticleDumpWriter::~ParticleDumpWriter() {
  try {
    Finish();
  } catch (...) {
  }
}

void ParticleDumpWriter::Write(std::int64_t step, double time, const Particles& particles,
                               const Eigen::Matrix3d& cell,
                               const Eigen::Matrix3d& velocity_gradient) {
  if (finished_) throw std::logic_error("ParticleDumpWriter::Write after Finish");
  if (format_ == DumpFormat::kLammps) {
    WriteLammpsFrame(step, particles, cell, velocity_gradient);
  } else {
    WriteVtuFrame(step, time, particles, velocity_gradient);
  }
  steps_.push_back(step);
  times_.push_back(time);
}

void ParticleDumpWriter::WriteLammpsFrame(std::int64_t step, const Particles& p,
                                          const Eigen::Matrix3d& cell, const Eigen::Matrix3d& l) {
  const LammpsBox b = BoxOf(cell);
  const Eigen::Matrix3d qt = b.q.transpose();
  const Eigen::Matrix3d rinv = b.r.inverse();
  const Eigen::Matrix3d& r = b.r;
  const double xy = r(0, 1), xz = r(0, 2), yz = r(1, 2);
  // Bounding box of the tilted cell, as LAMMPS writes it (dump "BOX BOUNDS xy xz yz").
  const double xlo = std::min({0.0, xy, xz, xy + xz});
  const double xhi = r(0, 0) + std::max({0.0, xy, xz, xy + xz});
  const double ylo = std::min(0.0, yz), yhi = r(1, 1) + std::max(0.0, yz);
  std::ostream& o = lammps_;
  o << "ITEM: TIMESTEP\n" << step << "\nITEM: NUMBER OF ATOMS\n" << p.Size() << "\n";
  o << "ITEM: BOX BOUNDS xy xz yz pp pp pp\n";
  o << Num(xlo) << ' ' << Num(xhi) << ' ' << Num(xy) << '\n';
  o << Num(ylo) << ' ' << Num(yhi) << ' ' << Num(xz) << '\n';
  o << Num(0.0) << ' ' << Num(r(2, 2)) << ' ' << Num(yz) << '\n';
  o << "ITEM: ATOMS";
  for (const char* c : kColumns) o << ' ' << c;
  o << '\n';
  for (std::size_t i = 0; i < p.Size(); ++i) {
    Eigen::Vector3d x = qt * p.position[i];
    x -= r * (rinv * x).array().floor().matrix();
    const Eigen::Vector3d v = qt * (p.velocity[i] + l * p.position[i]);
    const Eigen::Vector3d w = qt * p.spin[i];
    const Eigen::Vector3d f = qt * p.force[i];
    o << p.id[i] << " 1 " << Num(2.0 * p.radius[i]);
    const Eigen::Vector3d* vectors[] = {&x, &v, &w, &f};
    for (const Eigen::Vector3d* vec : vectors) {
      for (int k = 0; k < 3; ++k) o << ' ' << Num((*vec)[k]);
    }
    o << '\n';
  }
  o.flush();
  if (!o) throw std::runtime_error("write failed: " + path_);
}

void ParticleDumpWriter::WriteVtuFrame(std::int64_t step, double time, const Particles& p,
                                       const Eigen::Matrix3d& l) {
  const std::string file = VtuPath(path_, step);
  std::ofstream o(file, std::ios::trunc);
  if (!o) throw std::runtime_error("cannot write particle dump " + file);
  const std::size_t n = p.Size();
  o << "<?xml version=\"1.0\"?>\n";
  o << "<!-- lode particle dump, code version " << lode::Version()
    << "; command, conventions and columns in "
    << std::filesystem::path(StemPath(path_, ".json")).filename().string() << " -->\n";
  o << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\">\n<UnstructuredGrid>\n";
  o << "<FieldData>\n<DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" "
       "format=\"ascii\">"
    << Num(time)
    << "</DataArray>\n<DataArray type=\"Int64\" Name=\"STEP\" NumberOfTuples=\"1\" "
       "format=\"ascii\">"
    << step << "</DataArray>\n</FieldData>\n";
  o << "<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n";
  o << "<PointData Scalars=\"diameter\" Vectors=\"velocity\">\n";
  o << "<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << p.id[i] << '\n';
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"type\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "1\n";
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"diameter\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << Num(2.0 * p.radius[i]) << '\n';
  o << "</DataArray>\n";
  auto vectors = [&](const char* name, auto&& value) {
    o << "<DataArray type=\"Float64\" Name=\"" << name
      << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d v = value(i);
      o << Num(v[0]) << ' ' << Num(v[1]) << ' ' << Num(v[2]) << '\n';
    }
    o << "</DataArray>\n";
  };
  vectors("velocity",
          [&](std::size_t i) -> Eigen::Vector3d { return p.velocity[i] + l * p.position[i]; });
  vectors("omega", [&](std::size_t i) -> Eigen::Vector3d { return p.spin[i]; });
  vectors("force", [&](std::size_t i) -> Eigen::Vector3d { return p.force[i]; });
  o << "</PointData>\n<Points>\n";
  vectors("position", [&](std::size_t i) -> Eigen::Vector3d { return p.position[i]; });
  o << "</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i << '\n';
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i + 1 << '\n';
  o << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "1\n";  // VTK_VERTEX
  o << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  o.close();
  if (!o) throw std::runtime_error("write failed: " + file);
  files_.push_back(file);
}

void ParticleDumpWriter::Finish() {
  if (finished_) return;
  finished_ = true;
  std::string sidecar;
  nlohmann::json j;
  j["schema"] = "lode.particle_dump";
  j["schema_version"] = 1;
  j["command"] = command_;
  j["code_version"] = std::string(lode::Version());
  j["conventions"] = std::string(lode::Conventions());
  j["velocities"] = "lab velocity v = c + L x (c: peculiar velocity of the engine)";
  j["steps"] = steps_;
  if (format_ == DumpFormat::kLammps) {
    lammps_.close();
    if (!lammps_) throw std::runtime_error("write failed: " + path_);
    j["format"] = "lammps-dump";
    j["columns"] = kColumns;
    j["frame"] = "LAMMPS box frame: H = Q R, vectors rotated by Q^T, positions wrapped";
    sidecar = path_ + ".json";
  } else {
    const std::string pvd = StemPath(path_, ".pvd");
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
    for (std::size_t k = 0; k < steps_.size(); ++k) {
      o << "<DataSet timestep=\"" << Num(times_[k]) << "\" file=\""
        << std::filesystem::path(VtuPath(path_, steps_[k])).filename().string() << "\"/>\n";
    }
    o << "</Collection>\n</VTKFile>\n";
    io::WriteFileAtomic(pvd, o.str());
    files_.push_back(pvd);
    j["format"] = "vtu";
    j["point_data"] = {"id", "type", "diameter", "velocity", "omega", "force"};
    j["frame"] = "flow frame (the cell H as the engine holds it)";
    j["collection"] = std::filesystem::path(pvd).filename().string();
    sidecar = StemPath(path_, ".json");
  }
  io::WriteFileAtomic(sidecar, j.dump(2) + "\n");
}

}  // namespace lode::dem
