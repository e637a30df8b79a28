// Test of vumat_ (liblode_umat.so) called as Abaqus/Explicit calls it: column-major
// (nblock, ncomp) arrays, components 11 22 33 12 23 31, tensor shears, the CMNAME length as a
// trailing size_t. Checks against LinkedModel::Update (the UMAT's and `lode drive`'s
// single-point update, bit for bit), the data-check elastic response, plane strain, a failed
// point, annealing, bad PROPS and the energies. Usage: lode_vumat_check MODEL.json, with
// LODE_UMAT_MODEL set to the same file. Exit status 0 when every check passes.
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "linking_kernel.hpp"

extern "C" void vumat_(const int* nblock, const int* ndir, const int* nshr, const int* nstatev,
                       const int* nfieldv, const int* nprops, const int* lanneal,
                       const double* step_time, const double* total_time, const double* dt,
                       const char* cmname, const double* coord_mp, const double* char_length,
                       const double* props, const double* density, const double* strain_inc,
                       const double* rel_spin_inc, const double* temp_old,
                       const double* stretch_old, const double* defgrad_old,
                       const double* field_old, const double* stress_old, const double* state_old,
                       const double* ener_intern_old, const double* ener_inelas_old,
                       const double* temp_new, const double* stretch_new, const double* defgrad_new,
                       const double* field_new, double* stress_new, double* state_new,
                       double* ener_intern_new, double* ener_inelas_new, std::size_t cmname_len);

namespace {

int failures = 0;
void Check(bool ok, const std::string& what) {
  if (!ok) {
    std::printf("FAIL %s\n", what.c_str());
    ++failures;
  }
}

constexpr int kI[6] = {0, 1, 2, 0, 1, 2};  // VUMAT order 11 22 33 12 23 31
constexpr int kJ[6] = {0, 1, 2, 1, 2, 0};

struct Call {
  int nblock, ndir, nshr, nstatev = 2, lanneal = 0;
  double step_time = 0.1, total_time = 0.1, dt = 1e-3;
  std::vector<double> props{1.0, 0.0, 50.0};
  std::vector<double> density, strain, stress_old, e_in_old, e_inel_old;
  std::vector<double> stress_new, state_new, e_in_new, e_inel_new;

  Call(int n, int ns) : nblock(n), ndir(3), nshr(ns) {
    const std::size_t nc = static_cast<std::size_t>(n) * (3 + ns);
    density.assign(n, 2.0);
    strain.assign(nc, 0.0);
    stress_old.assign(nc, 0.0);
    e_in_old.assign(n, 0.25);
    e_inel_old.assign(n, 0.125);
    stress_new.assign(nc, -99.0);
    state_new.assign(static_cast<std::size_t>(n) * nstatev, -99.0);
    e_in_new.assign(n, -99.0);
    e_inel_new.assign(n, -99.0);
  }
  int Ncomp() const { return ndir + nshr; }
  double& De(int k, int c) { return strain[k + nblock * c]; }
  double& So(int k, int c) { return stress_old[k + nblock * c]; }
  double Sn(int k, int c) const { return stress_new[k + nblock * c]; }
  void Run() {
    const int nfieldv = 0, nprops = static_cast<int>(props.size());
    const char cmname[] = "LODE";
    const std::vector<double> unused(static_cast<std::size_t>(nblock) * 9, 0.0);
    vumat_(&nblock, &ndir, &nshr, &nstatev, &nfieldv, &nprops, &lanneal, &step_time, &total_time,
           &dt, cmname, unused.data(), unused.data(), props.data(), density.data(), strain.data(),
           unused.data(), unused.data(), unused.data(), unused.data(), unused.data(),
           stress_old.data(), unused.data(), e_in_old.data(), e_inel_old.data(), unused.data(),
           unused.data(), unused.data(), unused.data(), stress_new.data(), state_new.data(),
           e_in_new.data(), e_inel_new.data(), 4);
  }
};

// Random strain increments (tensor shears) and a compressive old stress.
void Fill(Call* c, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < c->nblock; ++k) {
    const double scale = 1e-4 * std::pow(10.0, 2.0 * u(rng));
    for (int q = 0; q < c->Ncomp(); ++q) c->De(k, q) = scale * u(rng);
    const double p = 1.0 + 0.5 * u(rng);
    for (int q = 0; q < c->Ncomp(); ++q) c->So(k, q) = (q < 3 ? -p : 0.0) + 0.05 * u(rng);
  }
}

// The energies the VUMAT must write (midpoint rule, per unit mass).
void ExpectEnergies(const Call& c, int k, const std::string& where) {
  double w = 0.0;
  for (int q = 0; q < c.Ncomp(); ++q) {
    w += (q < 3 ? 0.5 : 1.0) * (c.stress_old[k + c.nblock * q] + c.Sn(k, q)) *
         c.strain[k + c.nblock * q];
  }
  const double tr = c.strain[k] + c.strain[k + c.nblock] + c.strain[k + 2 * c.nblock];
  const double p_old =
      -(c.stress_old[k] + c.stress_old[k + c.nblock] + c.stress_old[k + 2 * c.nblock]) / 3.0;
  const double p_new = -(c.Sn(k, 0) + c.Sn(k, 1) + c.Sn(k, 2)) / 3.0;
  const double w_dev = w + 0.5 * (p_old + p_new) * tr;
  const double tol = 1e-12 * (std::abs(w) + std::abs(w_dev)) + 1e-300;
  Check(std::abs(c.e_in_new[k] - (c.e_in_old[k] + w / c.density[k])) <= tol,
        where + ": internal energy");
  Check(std::abs(c.e_inel_new[k] - (c.e_inel_old[k] + w_dev / c.density[k])) <= tol,
        where + ": inelastic energy");
}

void ExpectKept(const Call& c, int k, const std::string& where) {
  for (int q = 0; q < c.Ncomp(); ++q) {
    Check(c.Sn(k, q) == c.stress_old[k + c.nblock * q], where + ": old stress kept");
  }
  Check(c.e_in_new[k] == c.e_in_old[k] && c.e_inel_new[k] == c.e_inel_old[k],
        where + ": energies kept");
}

// Law steps in 3D (nshr 3) and plane strain (nshr 1) against Update, bit for bit, with a NaN
// point that must keep its old stress.
void LawSteps(const lode::linking::LinkedModel& model, int nshr, std::mt19937_64& rng) {
  Call c(300, nshr);  // more than two of the VUMAT's internal chunks
  Fill(&c, rng);
  c.De(7, 0) = std::numeric_limits<double>::quiet_NaN();
  c.Run();
  const std::string tag = "nshr " + std::to_string(nshr);
  int compared = 0;
  for (int k = 0; k < c.nblock; ++k) {
    const std::string where = tag + " point " + std::to_string(k);
    lode::linking::Mat3 rate = lode::linking::Mat3::Zero();
    for (int q = 0; q < c.Ncomp(); ++q) {
      rate(kI[q], kJ[q]) = c.De(k, q) / c.dt;
      rate(kJ[q], kI[q]) = c.De(k, q) / c.dt;
    }
    const double p0 = -(c.So(k, 0) + c.So(k, 1) + c.So(k, 2)) / 3.0;
    const lode::linking::PointUpdate r = model.Update(rate, c.dt, c.props[2], p0, false);
    if (r.status == lode::linking::PointStatus::kFailed) {
      Check(k == 7, where + ": unexpected failure " + r.error);
      ExpectKept(c, k, where);
      Check(c.state_new[k] == -1.0, where + ": status -1");
      continue;
    }
    // Direct components bit for bit; shears within 2 ulp (the array update returns Mandel
    // shears, sqrt2 sigma_ij, which the VUMAT scales back by 1/sqrt2).
    for (int q = 0; q < c.Ncomp(); ++q) {
      const double want = r.stress(kI[q], kJ[q]);
      const bool same = q < 3
                            ? std::memcmp(&want, &c.stress_new[k + c.nblock * q], sizeof want) == 0
                            : std::abs(c.Sn(k, q) - want) <= 4.5e-16 * std::abs(want);
      Check(same, where + " component " + std::to_string(q) + ": " + std::to_string(c.Sn(k, q)) +
                      " vs Update " + std::to_string(want));
    }
    Check(c.state_new[k] == static_cast<int>(r.status), where + ": status");
    Check(c.state_new[k + c.nblock] == r.pressure, where + ": P_{n+1}");
    ExpectEnergies(c, k, where);
    ++compared;
  }
  Check(compared == c.nblock - 1, tag + ": every point but the NaN one compared");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL.json\n", argv[0]);
    return 2;
  }
  const auto model = lode::linking::LinkedModel::FromFile(argv[1]);
  std::mt19937_64 rng(5);
  LawSteps(*model, 3, rng);
  LawSteps(*model, 1, rng);

  {  // the data check: elastic, G = 0.6 K by default and PROPS(6) when given
    for (double g : {0.0, 7.0}) {
      Call c(5, 3);
      Fill(&c, rng);
      c.step_time = c.total_time = 0.0;
      if (g > 0.0) c.props = {1.0, 0.0, 50.0, 0.0, 0.0, g};
      c.Run();
      const double bulk = 50.0, shear = g > 0.0 ? g : 0.6 * bulk;
      for (int k = 0; k < c.nblock; ++k) {
        const double tr = c.De(k, 0) + c.De(k, 1) + c.De(k, 2);
        for (int q = 0; q < 6; ++q) {
          const double want =
              c.So(k, q) + (q < 3 ? bulk * tr + 2.0 * shear * (c.De(k, q) - tr / 3.0)
                                  : 2.0 * shear * c.De(k, q));
          Check(std::abs(c.Sn(k, q) - want) <= 1e-14 * (1.0 + std::abs(want)),
                "data check G " + std::to_string(shear) + " point " + std::to_string(k));
        }
        ExpectEnergies(c, k, "data check");
      }
    }
  }
  {  // annealing: the old stress
    Call c(4, 3);
    Fill(&c, rng);
    c.lanneal = 1;
    c.Run();
    for (int k = 0; k < c.nblock; ++k) ExpectKept(c, k, "lanneal");
  }
  {  // bad PROPS: the old stress and status -1 (reported once on stderr)
    Call c(4, 3);
    Fill(&c, rng);
    c.props = {2.0, 0.0, 50.0};
    c.Run();
    for (int k = 0; k < c.nblock; ++k) {
      ExpectKept(c, k, "bad PROPS");
      Check(c.state_new[k] == -1.0, "bad PROPS: status -1");
    }
  }
  if (failures > 0) {
    std::printf("%d check(s) failed\n", failures);
    return 1;
  }
  std::printf("vumat_check: all checks passed\n");
  return 0;
}
