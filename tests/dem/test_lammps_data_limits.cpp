// LAMMPS data reader limits (lammps_data.hpp; issue 19 item 4, cases 6, 9 and 18 of its list):
// the atom count is checked against the file before anything is allocated, boxes need lo < hi,
// atoms must lie in the box unless wrapped by request, and errors name FILE:LINE.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdio>
#include <string>

#include "lode/dem/lammps_data.hpp"

namespace {

using lode::dem::LammpsReadOptions;
using lode::dem::ParseLammpsData;

// n^3 spheres of diameter 1 on a cubic lattice of spacing 1.2; `x_bounds` replaces "0 L".
std::string Lattice(int n, const std::string& x_bounds = "", const std::string& tilt = "0 0 0") {
  const double a = 1.2, l = a * n;
  std::string s = "test lattice\n\n" + std::to_string(n * n * n) + " atoms\n1 atom types\n\n";
  s += (x_bounds.empty() ? "0 " + std::to_string(l) : x_bounds) + " xlo xhi\n";
  s += "0 " + std::to_string(l) + " ylo yhi\n0 " + std::to_string(l) + " zlo zhi\n";
  s += tilt + " xy xz yz\n\nAtoms # sphere\n\n";
  int id = 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        char line[160];
        std::snprintf(line, sizeof line, "%d 1 1 1.909859 %.6f %.6f %.6f\n", id++, a * (i + 0.5),
                      a * (j + 0.5), a * (k + 0.5));
        s += line;
      }
  return s;
}

std::string Refusal(const std::string& text, const LammpsReadOptions& o = {}) {
  try {
    (void)ParseLammpsData(text, "f.data", o);
    return "(accepted)";
  } catch (const std::runtime_error& e) {
    return e.what();
  }
}

TEST(LammpsDataLimits, ValidLatticeReads) {
  const auto d = ParseLammpsData(Lattice(3), "f.data");
  EXPECT_EQ(d.particles.Size(), 27u);
  EXPECT_NEAR(d.cell(0, 0), 3.6, 1e-12);
}

// Cases 6 and 9: 5e6 atoms claimed by a small file took 772 MB; 4e9 threw std::bad_alloc.
TEST(LammpsDataLimits, AtomCountAboveWhatTheFileHoldsIsRefusedFirst) {
  for (const std::string claim : {"5000000", "4000000000", "28"}) {
    std::string text = Lattice(3);
    text.replace(text.find("27 atoms"), 2, claim);
    const std::string m = Refusal(text);
    if (claim == "28") {  // within what the file could hold: counted
      EXPECT_NE(m.find("fewer Atoms lines than atoms"), std::string::npos) << m;
    } else {
      EXPECT_EQ(m.rfind("f.data:3: header claims " + claim + " atoms, but a file of ", 0), 0u) << m;
    }
  }
}

// Case 18: boxes with xlo > xhi and atoms outside the box were accepted.
TEST(LammpsDataLimits, BoxesNeedLoBelowHi) {
  for (const std::string bounds : {"3.6 0", "1 1", "-0 0"}) {
    const std::string m = Refusal(Lattice(3, bounds));
    EXPECT_NE(m.find("do not satisfy xlo < xhi"), std::string::npos) << bounds << ": " << m;
    EXPECT_EQ(m.rfind("f.data:", 0), 0u) << m;
  }
  const std::string m = Refusal(Lattice(3, "0 nan"));  // not a number for the stream
  EXPECT_EQ(m.rfind("f.data:6: cannot parse header line", 0), 0u) << m;
}

TEST(LammpsDataLimits, AtomsOutsideTheBoxAreRefusedUnlessWrapped) {
  const std::string text = Lattice(3, "0 2.9");  // the last layer (x = 3.0) lies outside
  const std::string m = Refusal(text);
  EXPECT_NE(m.find("is outside the box (wrap it into the box with --wrap-atoms)"),
            std::string::npos)
      << m;
  EXPECT_EQ(m.rfind("f.data:", 0), 0u) << m;
  LammpsReadOptions wrap;
  wrap.wrap_atoms = true;
  const auto d = ParseLammpsData(text, "f.data", wrap);
  ASSERT_EQ(d.particles.Size(), 27u);
  for (std::size_t i = 0; i < d.particles.Size(); ++i) {
    const double x = d.particles.position[i][0];
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 2.9);
    // Wrapped once: image flag +1, unwrapped position x + 2.9 unchanged (3.0).
    if (d.particles.image[i][0] != 0) {
      EXPECT_EQ(d.particles.image[i][0], 1);
      EXPECT_NEAR(x + 2.9, 3.0, 1e-9);
    }
  }
  // Triclinic: the test is in the box's own (fractional) coordinates. With xy = 1 the atom at
  // (0.6, 3.0) lies left of the tilted box although 0 <= x < Lx.
  EXPECT_EQ(Refusal(Lattice(3, "", "0.5 0 0")), "(accepted)");
  EXPECT_NE(Refusal(Lattice(3, "", "1.0 0 0")).find("is outside the box"), std::string::npos);
}

// A fuzzing finding: wrapping an atom 1e20 box lengths out converted the count of boxes to an
// int (undefined behaviour). An atom more than 1e6 box lengths out is refused; one a few boxes
// out is still wrapped.
TEST(LammpsDataLimits, AtomsTooFarOutToWrapAreRefused) {
  LammpsReadOptions wrap;
  wrap.wrap_atoms = true;
  const std::string first = "1 1 1 1.909859 0.600000 0.600000 0.600000";
  auto with_first_atom = [&](const std::string& line) {
    std::string text = Lattice(3);
    text.replace(text.find(first), first.size(), line);
    return text;
  };
  for (const std::string far : {"1 1 1 1.909859 3.6e20 0.6 0.6", "1 1 1 1.909859 -7.0e6 0.6 0.6",
                                "1 1 1 1.909859 0.6 inf 0.6"}) {
    const std::string m = Refusal(with_first_atom(far), wrap);
    if (far.find("inf") != std::string::npos) {  // not a number for the stream
      EXPECT_EQ(m.rfind("f.data:", 0), 0u) << m;
      continue;
    }
    EXPECT_NE(m.find("is more than 1e6 box lengths outside the box"), std::string::npos) << m;
    EXPECT_EQ(m.rfind("f.data:", 0), 0u) << m;
  }
  // Seven boxes out: wrapped, with image flag 7.
  const auto d = ParseLammpsData(with_first_atom("1 1 1 1.909859 25.8 0.6 0.6"), "f.data", wrap);
  ASSERT_EQ(d.particles.Size(), 27u);
  EXPECT_EQ(d.particles.image[0][0], 7);
  EXPECT_NEAR(d.particles.position[0][0], 0.6, 1e-9);
}

TEST(LammpsDataLimits, BadAtomLinesNameTheirLine) {
  std::string text = Lattice(2);
  text.replace(text.find("0.600000 0.600000 0.600000"), 8, "nan     ");
  EXPECT_EQ(Refusal(text).rfind("f.data:13: bad Atoms line", 0), 0u) << Refusal(text);
}

}  // namespace
