// LAMMPS data files, atom style sphere (see lammps_data.hpp).
#include "lode/dem/lammps_data.hpp"

#include <Eigen/Dense>

#include "lode/constitutive/file_io.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace lode::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string StripComment(const std::string& s) {
  const auto h = s.find('#');
  return Trim(h == std::string::npos ? s : s.substr(0, h));
}

[[noreturn]] void Fail(const std::string& path, int line, const std::string& what) {
  std::ostringstream os;
  os << path << ":" << line << ": " << what;
  throw std::runtime_error(os.str());
}

}  // namespace

LammpsData ReadLammpsData(const std::string& path, const LammpsReadOptions& options) {
  return ParseLammpsData(io::ReadFile(path, options.max_bytes, "LAMMPS data file"), path, options);
}

LammpsData ParseLammpsData(const std::string& text, const std::string& path,
                           const LammpsReadOptions& options) {
  std::istringstream in(text);
  LammpsData out;
  std::string line;
  int lineno = 0;
  std::getline(in, out.header);
  ++lineno;
  long natoms = -1;
  int natoms_line = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, tilt[3] = {0, 0, 0};
  bool have_box[3] = {false, false, false};
  std::string section;
  // Header: keyword lines until the first section name.
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = StripComment(line);
    if (t.empty()) continue;
    std::istringstream is(t);
    if (t.find("atoms") != std::string::npos && t.find("types") == std::string::npos &&
        std::isdigit(static_cast<unsigned char>(t[0]))) {
      is >> natoms;
      natoms_line = lineno;
    } else if (t.find("xlo xhi") != std::string::npos) {
      is >> lo[0] >> hi[0];
      have_box[0] = true;
    } else if (t.find("ylo yhi") != std::string::npos) {
      is >> lo[1] >> hi[1];
      have_box[1] = true;
    } else if (t.find("zlo zhi") != std::string::npos) {
      is >> lo[2] >> hi[2];
      have_box[2] = true;
    } else if (t.find("xy xz yz") != std::string::npos) {
      is >> tilt[0] >> tilt[1] >> tilt[2];
    } else if (std::isalpha(static_cast<unsigned char>(t[0]))) {
      section = Trim(line);
      break;
    }
    if (!is && !std::isalpha(static_cast<unsigned char>(t[0])))
      Fail(path, lineno, "cannot parse header line '" + io::Excerpt(t) + "'");
  }
  if (natoms <= 0) Fail(path, lineno, "no 'N atoms' line in the header");
  // Each Atoms line holds at least 7 numbers ("1 1 1 1 0 0 0\n", 14 bytes): a header claiming
  // more atoms than the file can hold is refused before anything is allocated.
  constexpr long kMinAtomLineBytes = 14;
  if (natoms > static_cast<long>(text.size()) / kMinAtomLineBytes) {
    Fail(path, natoms_line,
         "header claims " + std::to_string(natoms) + " atoms, but a file of " +
             std::to_string(text.size()) + " bytes holds at most " +
             std::to_string(static_cast<long>(text.size()) / kMinAtomLineBytes) + " Atoms lines");
  }
  if (!have_box[0] || !have_box[1] || !have_box[2]) Fail(path, lineno, "box bounds missing");
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || !(lo[k] < hi[k])) {
      std::ostringstream os;
      os << std::setprecision(17) << "box bounds " << kAxis[k] << "lo " << lo[k] << " and "
         << kAxis[k] << "hi " << hi[k] << " do not satisfy " << kAxis[k] << "lo < " << kAxis[k]
         << "hi";
      Fail(path, lineno, os.str());
    }
    if (!std::isfinite(tilt[k])) Fail(path, lineno, "tilt factors must be finite");
  }
  const Eigen::Matrix3d box_cell = (Eigen::Matrix3d() << hi[0] - lo[0], tilt[0], tilt[1], 0.0,
                                    hi[1] - lo[1], tilt[2], 0.0, 0.0, hi[2] - lo[2])
                                       .finished();
  const Eigen::Matrix3d box_inv = box_cell.inverse();
  const auto n = static_cast<std::size_t>(natoms);
  Particles& p = out.particles;
  p.Resize(n);
  std::map<std::int64_t, std::size_t> index;
  bool have_atoms = false;
  while (!section.empty()) {
    const std::string name = Trim(section.substr(0, section.find('#')));
    std::string next;
    // Sections: blank line, then data lines, until the next section name.
    std::size_t count = 0;
    while (std::getline(in, line)) {
      ++lineno;
      const std::string t = StripComment(line);
      if (t.empty()) continue;
      if (std::isalpha(static_cast<unsigned char>(t[0]))) {
        next = Trim(line);
        break;
      }
      std::istringstream is(t);
      if (name == "Atoms") {
        if (section.find('#') != std::string::npos && section.find("sphere") == std::string::npos)
          Fail(path, lineno, "atom style is not sphere: '" + io::Excerpt(section) + "'");
        if (count >= n) Fail(path, lineno, "more Atoms lines than atoms");
        std::int64_t id = 0;
        int type = 0;
        double d = 0, dens = 0, x = 0, y = 0, z = 0;
        is >> id >> type >> d >> dens >> x >> y >> z;
        if (!is) Fail(path, lineno, "bad Atoms line (want id type diameter density x y z)");
        int im[3] = {0, 0, 0};
        is >> im[0] >> im[1] >> im[2];
        if (!is) im[0] = im[1] = im[2] = 0;
        if (std::abs(im[0]) > 1000000 || std::abs(im[1]) > 1000000 || std::abs(im[2]) > 1000000)
          Fail(path, lineno, "image flags beyond +-1000000");
        if (!(d > 0.0) || !(dens > 0.0) || !std::isfinite(d) || !std::isfinite(dens))
          Fail(path, lineno, "diameter and density must be finite and > 0");
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
          Fail(path, lineno, "atom position must be finite");
        // Fractional coordinates in the (triclinic) box: inside is [0, 1) up to rounding.
        Eigen::Vector3d s = box_inv * Eigen::Vector3d(x - lo[0], y - lo[1], z - lo[2]);
        constexpr double kBoxTolerance = 1e-9;
        if ((s.array() < -kBoxTolerance).any() || (s.array() > 1.0 + kBoxTolerance).any()) {
          if (!options.wrap_atoms) {
            std::ostringstream os;
            os << std::setprecision(17) << "atom " << id << " at (" << x << ", " << y << ", " << z
               << ") is outside the box (wrap it into the box with --wrap-atoms)";
            Fail(path, lineno, os.str());
          }
          const Eigen::Vector3d fl = s.array().floor();
          // The image flags stay ints (read within +-1e6): an atom more than 1e6 box lengths
          // out is refused, not wrapped.
          constexpr double kMaxBoxesOut = 1e6;
          if (!(fl.cwiseAbs().maxCoeff() <= kMaxBoxesOut)) {
            std::ostringstream os;
            os << std::setprecision(17) << "atom " << id << " at (" << x << ", " << y << ", " << z
               << ") is more than 1e6 box lengths outside the box";
            Fail(path, lineno, os.str());
          }
          const Eigen::Vector3d shifted = box_cell * fl;
          x -= shifted[0];
          y -= shifted[1];
          z -= shifted[2];
          for (int k = 0; k < 3; ++k) im[k] += static_cast<int>(fl[k]);
        }
        const double r = 0.5 * d;
        p.id[count] = id;
        p.radius[count] = r;
        p.mass[count] = 4.0 * kPi / 3.0 * r * r * r * dens;
        p.position[count] = Eigen::Vector3d(x - lo[0], y - lo[1], z - lo[2]);
        p.image[count] = Eigen::Vector3i(im[0], im[1], im[2]);
        if (!index.emplace(id, count).second) Fail(path, lineno, "duplicate atom id");
        ++count;
      } else if (name == "Velocities") {
        std::int64_t id = 0;
        double v[6];
        is >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5];
        if (!is) Fail(path, lineno, "bad Velocities line (want id vx vy vz wx wy wz)");
        const auto it = index.find(id);
        if (it == index.end()) Fail(path, lineno, "velocity for unknown atom id");
        p.velocity[it->second] = Eigen::Vector3d(v[0], v[1], v[2]);
        p.spin[it->second] = Eigen::Vector3d(v[3], v[4], v[5]);
        ++count;
      }
      // Other sections are skipped.
    }
    if (name == "Atoms") {
      if (count != n) Fail(path, lineno, "fewer Atoms lines than atoms");
      have_atoms = true;
    }
    section = next;
  }
  if (!have_atoms) Fail(path, lineno, "no Atoms section");
  out.cell = box_cell;
  out.origin = Eigen::Vector3d(lo[0], lo[1], lo[2]);
  return out;
}

void WriteLammpsData(const std::string& path, const Particles& particles,
                     const Eigen::Matrix3d& cell, const Eigen::Matrix3d& velocity_gradient,
                     bool lab_velocities) {
  if (!(cell.determinant() > 0.0))
    throw std::invalid_argument("WriteLammpsData: cell must be right-handed (det H > 0)");
  // H = Q R with R upper triangular, positive diagonal: R is LAMMPS's box.
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(cell);
  Eigen::Matrix3d q = qr.householderQ();
  Eigen::Matrix3d r = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int k = 0; k < 3; ++k)
    if (r(k, k) < 0.0) {
      r.row(k) *= -1.0;
      q.col(k) *= -1.0;
    }
  const Eigen::Matrix3d qt = q.transpose();
  const Eigen::Matrix3d rinv = r.inverse();
  std::ostringstream out;
  out << "LAMMPS data file written by lode (atom style sphere)\n\n";
  out << particles.Size() << " atoms\n1 atom types\n\n";
  out << std::setprecision(17);
  out << 0.0 << " " << r(0, 0) << " xlo xhi\n";
  out << 0.0 << " " << r(1, 1) << " ylo yhi\n";
  out << 0.0 << " " << r(2, 2) << " zlo zhi\n";
  out << r(0, 1) << " " << r(0, 2) << " " << r(1, 2) << " xy xz yz\n\n";
  out << "Atoms # sphere\n\n";
  std::vector<Eigen::Vector3d> rotated(particles.Size());
  for (std::size_t i = 0; i < particles.Size(); ++i) {
    Eigen::Vector3d x = qt * particles.position[i];
    Eigen::Vector3d s = rinv * x;
    const Eigen::Vector3d fl = s.array().floor();
    x -= r * fl;
    const Eigen::Vector3i img = particles.image[i] + fl.cast<int>();
    const double d = 2.0 * particles.radius[i];
    const double dens = particles.mass[i] / (kPi / 6.0 * d * d * d);
    out << particles.id[i] << " 1 " << d << " " << dens << " " << x[0] << " " << x[1] << " " << x[2]
        << " " << img[0] << " " << img[1] << " " << img[2] << "\n";
  }
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < particles.Size(); ++i) {
    Eigen::Vector3d v = particles.velocity[i];
    if (lab_velocities) v += velocity_gradient * particles.position[i];
    v = qt * v;
    const Eigen::Vector3d w = qt * particles.spin[i];
    out << particles.id[i] << " " << v[0] << " " << v[1] << " " << v[2] << " " << w[0] << " "
        << w[1] << " " << w[2] << "\n";
  }
  io::WriteFileAtomic(path, out.str());
}

}  // namespace lode::dem
