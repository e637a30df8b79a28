// Particle dumps (dem/include/lode/dem/particle_dump.hpp): a LAMMPS dump frame read back gives
// the particles' numbers in LAMMPS's box frame, the same as the data file writer's; `lode dem
// run --dump --write-data` writes frames at the requested steps whose last frame is the final
// state of the data file. (The VTU files are parsed as XML in tests/python/test_dumps.py.)
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "lode/dem/lammps_data.hpp"
#include "lode/dem/particle_dump.hpp"

namespace {

namespace fs = std::filesystem;
using lode::dem::DumpFormat;
using lode::dem::Particles;

struct Frame {
  long long step = -1;
  Eigen::Matrix<double, 3, 3> bounds;  // rows: lo hi tilt
  std::vector<std::string> columns;
  std::vector<std::vector<double>> atoms;
  std::map<long long, std::size_t> row_of_id;
  double Col(long long id, const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (columns[c] == name) return atoms.at(row_of_id.at(id)).at(c);
    }
    ADD_FAILURE() << "no column " << name;
    return NAN;
  }
};

// A small reader of LAMMPS dump text (ITEM sections), independent of the writer.
std::vector<Frame> ReadDump(const std::string& path) {
  std::ifstream in(path);
  std::vector<Frame> frames;
  std::string line;
  while (std::getline(in, line)) {
    if (line == "ITEM: TIMESTEP") {
      frames.emplace_back();
      std::getline(in, line);
      frames.back().step = std::stoll(line);
    } else if (line == "ITEM: NUMBER OF ATOMS") {
      std::getline(in, line);
      frames.back().atoms.resize(std::stoul(line));
    } else if (line.rfind("ITEM: BOX BOUNDS xy xz yz", 0) == 0) {
      for (int r = 0; r < 3; ++r) {
        std::getline(in, line);
        std::istringstream is(line);
        is >> frames.back().bounds(r, 0) >> frames.back().bounds(r, 1) >>
            frames.back().bounds(r, 2);
      }
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      Frame& f = frames.back();
      std::istringstream hs(line.substr(11));
      std::string name;
      while (hs >> name) f.columns.push_back(name);
      for (std::size_t i = 0; i < f.atoms.size(); ++i) {
        std::getline(in, line);
        std::istringstream is(line);
        double v = 0.0;
        while (is >> v) f.atoms[i].push_back(v);
        EXPECT_EQ(f.atoms[i].size(), f.columns.size()) << line;
        f.row_of_id[static_cast<long long>(f.atoms[i][0])] = i;
      }
    }
  }
  return frames;
}

fs::path Dir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "particle_dump" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Particles MakeParticles() {
  Particles p;
  p.Resize(4);
  for (int i = 0; i < 4; ++i) {
    p.id[i] = 10 + i;
    p.radius[i] = 0.5 + 0.05 * i;
    p.mass[i] = M_PI / 6.0 * std::pow(2 * p.radius[i], 3);
    p.position[i] = Eigen::Vector3d(0.3 + i, 1.7 - 0.4 * i, 0.2 * i + 0.1);
    p.velocity[i] = Eigen::Vector3d(0.01 * i, -0.02, 0.03 + 0.001 * i);
    p.spin[i] = Eigen::Vector3d(0.1, 0.2 * i, -0.3);
    p.force[i] = Eigen::Vector3d(1e-3 * i, 2e-3, -3e-3 * i);
    p.image[i] = Eigen::Vector3i::Zero();
  }
  return p;
}

TEST(ParticleDump, FormatNames) {
  EXPECT_EQ(lode::dem::DumpFormatForPath("a/b.vtu"), DumpFormat::kVtu);
  EXPECT_EQ(lode::dem::DumpFormatForPath("a/b.lammpstrj"), DumpFormat::kLammps);
  EXPECT_EQ(lode::dem::ParseDumpFormat("vtu"), DumpFormat::kVtu);
  EXPECT_FALSE(lode::dem::ParseDumpFormat("xyz").has_value());
}

// A general (rotated, sheared) cell: the dump's box is LAMMPS's R of H = Q R, the vectors are
// rotated by Q^T, and the positions agree with the data file writer's.
TEST(ParticleDump, LammpsFrameInTheBoxFrameOfTheDataFile) {
  const fs::path dir = Dir("frame");
  const Particles p = MakeParticles();
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  Eigen::Matrix3d r0;
  r0 << 5.0, 0.7, -0.4, 0.0, 4.0, 0.3, 0.0, 0.0, 6.0;
  const Eigen::Matrix3d cell = rot * r0;
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = 0.02;
  {
    lode::dem::ParticleDumpWriter w((dir / "d.lammpstrj").string(), DumpFormat::kLammps, "test");
    w.Write(7, 0.14, p, cell, l);
    w.Finish();
    EXPECT_EQ(w.Frames(), 1);
  }
  const auto frames = ReadDump((dir / "d.lammpstrj").string());
  ASSERT_EQ(frames.size(), 1u);
  const Frame& f = frames[0];
  EXPECT_EQ(f.step, 7);
  ASSERT_EQ(f.atoms.size(), 4u);
  // Tilts and box lengths of R (upper triangular, positive diagonal): the same as r0.
  EXPECT_NEAR(f.bounds(0, 2), 0.7, 1e-12);
  EXPECT_NEAR(f.bounds(1, 2), -0.4, 1e-12);
  EXPECT_NEAR(f.bounds(2, 2), 0.3, 1e-12);
  EXPECT_NEAR(f.bounds(2, 1) - f.bounds(2, 0), 6.0, 1e-12);
  lode::dem::WriteLammpsData((dir / "d.data").string(), p, cell, l, true);
  const auto data = lode::dem::ReadLammpsData((dir / "d.data").string());
  for (std::size_t i = 0; i < data.particles.Size(); ++i) {
    const long long id = data.particles.id[i];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(f.Col(id, std::string(1, "xyz"[k])),
                  data.particles.position[i][k] + data.origin[k], 1e-12);
      EXPECT_NEAR(f.Col(id, std::string("v") + "xyz"[k]), data.particles.velocity[i][k], 1e-14);
      EXPECT_NEAR(f.Col(id, std::string("omega") + "xyz"[k]), data.particles.spin[i][k], 1e-14);
    }
    EXPECT_NEAR(f.Col(id, "diameter"), 2 * data.particles.radius[i], 1e-15);
  }
  // Forces rotated like every vector: their length is kept.
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d fd(f.Col(p.id[i], "fx"), f.Col(p.id[i], "fy"), f.Col(p.id[i], "fz"));
    EXPECT_NEAR(fd.norm(), p.force[i].norm(), 1e-15);
    EXPECT_NEAR((rot.transpose() * p.force[i] - fd).norm(), 0.0, 1e-14);
  }
  EXPECT_TRUE(fs::exists(dir / "d.lammpstrj.json"));
}

TEST(ParticleDump, VtuSeriesAndCollection) {
  const fs::path dir = Dir("vtu");
  const Particles p = MakeParticles();
  Eigen::Matrix3d cell = Eigen::Matrix3d::Identity() * 5.0;
  {
    lode::dem::ParticleDumpWriter w((dir / "flow.vtu").string(), DumpFormat::kVtu, "test");
    w.Write(0, 0.0, p, cell, Eigen::Matrix3d::Zero());
    w.Write(50, 1.0, p, cell, Eigen::Matrix3d::Zero());
    w.Finish();
    EXPECT_EQ(w.Files().size(), 3u);
  }
  EXPECT_TRUE(fs::exists(dir / "flow_000000000.vtu"));
  EXPECT_TRUE(fs::exists(dir / "flow_000000050.vtu"));
  std::ifstream pvd(dir / "flow.pvd");
  std::stringstream ss;
  ss << pvd.rdbuf();
  EXPECT_NE(ss.str().find("file=\"flow_000000050.vtu\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "flow.json"));
}

// The command line: frames every N steps and at the end, the last one equal to --write-data.
TEST(ParticleDump, DemRunWritesFramesAndTheFinalState) {
  const fs::path dir = Dir("cli");
  const std::string cmd = std::string(LODE_EXECUTABLE) +
                          " dem run --flow txc --inertial-number 0.1 --mu-s 0.3 --fidelity smoke "
                          "--particles 120 --equilibration-strain 0.1 --window-start 0.15 "
                          "--window-end 0.3 --seed 3 --quiet --dump-every 1000 --out " +
                          (dir / "run.json").string() + " --dump " +
                          (dir / "run.lammpstrj").string() + " --write-data " +
                          (dir / "final.data").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto frames = ReadDump((dir / "run.lammpstrj").string());
  ASSERT_GE(frames.size(), 2u);
  for (std::size_t k = 0; k + 1 < frames.size(); ++k) {
    EXPECT_EQ(frames[k].step, 1000 * static_cast<long long>(k + 1));
    EXPECT_EQ(frames[k].atoms.size(), 120u);
  }
  const Frame& last = frames.back();
  EXPECT_GT(last.step, frames[frames.size() - 2].step);
  EXPECT_LT(last.step, frames[frames.size() - 2].step + 1000);
  const auto data = lode::dem::ReadLammpsData((dir / "final.data").string());
  ASSERT_EQ(data.particles.Size(), 120u);
  for (std::size_t i = 0; i < data.particles.Size(); ++i) {
    const long long id = data.particles.id[i];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(last.Col(id, std::string(1, "xyz"[k])),
                  data.particles.position[i][k] + data.origin[k], 1e-9);
      EXPECT_NEAR(last.Col(id, std::string("omega") + "xyz"[k]), data.particles.spin[i][k], 1e-12);
    }
    EXPECT_EQ(last.Col(id, "diameter"), 2 * data.particles.radius[i]);
  }
  // Misuse is a usage error (exit 2).
  const std::string bad = std::string(LODE_EXECUTABLE) +
                          " dem run --inertial-number 0.1 --mu-s 0.3 --fidelity smoke --dump x "
                          "--out " +
                          (dir / "bad.json").string() + " 2>/dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
}

}  // namespace
