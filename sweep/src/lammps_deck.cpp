// LAMMPS bridge, export: one point as a LAMMPS input deck (lammps.hpp).
#include <Eigen/Dense>
#include "lode/sweep/lammps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "lode/constitutive/version.hpp"
#include "lode/sweep/cost.hpp"

namespace lode::sweep {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Num(double v) {
  return FormatNumber(v);
}

// docs/conventions.md §2 principal deviatoric rates (x, y, z) of a flow of type theta and magnitude
// eps_S.
std::array<double, 3> PrincipalRates(double theta_deg, double eps) {
  const double t = theta_deg * kPi / 180.0;
  const double c = 2.0 / std::sqrt(3.0) * eps;
  return {c * std::cos(t - kPi / 6), -c * std::sin(t), -c * std::cos(t + kPi / 6)};
}

// Continues a '#' comment over the line breaks of `text`.
std::string CommentLines(std::string text) {
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '\n') out += "# ";
  }
  return out;
}

}  // namespace

LammpsExportOptions LammpsPointOptions(
    const FlowType& flow, double inertial_number, double mu_s, std::uint64_t seed,
    const std::string& fidelity,
    const std::vector<std::pair<std::string, double>>& knob_overrides) {
  if (!flow.IsValid()) throw std::invalid_argument("--theta-deg must lie in [-30, 30]");
  if (!(inertial_number > 0)) throw std::invalid_argument("--inertial-number must be > 0");
  if (!(mu_s >= 0)) throw std::invalid_argument("--mu-s must be >= 0");
  SweepConfig c = SinglePointConfig(fidelity, knob_overrides);
  LammpsExportOptions o;
  o.fidelity = c.resolved_fidelity;
  o.fidelity_label = c.FidelityLabel();
  o.point.flow = flow;
  o.point.mu_s = mu_s;
  o.point.inertial_number = inertial_number;
  o.point.seed = seed;
  // The same id a sweep gives this point.
  c.mu_s = {mu_s};
  c.inertial_numbers = {inertial_number};
  c.flows = {flow};
  c.seeds = {seed};
  o.point.id = ExpandGrid(c).front().id;
  return o;
}

bool LammpsExportOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  std::string e;
  if (!fidelity.IsValid(&e)) return bad(e);
  if (!(volume_fraction > 0.3 && volume_fraction < 0.74))
    return bad("--phi must lie in (0.3, 0.74)");
  if (setup_steps < 10) return bad("--setup-steps must be >= 10");
  if (!(min_box_length > 2.5)) return bad("--min-box-length must be > 2.5 (the list cutoff)");
  if (!(barostat_damping > 0)) return bad("--barostat-damping must be > 0");
  return true;
}

LammpsDeck ExportLammpsDeck(const LammpsExportOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  const SweepPoint& p = o.point;
  const dem::Fidelity& f = o.fidelity;
  const bool ss = p.flow.IsSimpleShear();
  const PointCost cost = EstimatePointCost(f, p.inertial_number);
  const double eps = cost.strain_rate;
  const double t_eq = std::max(f.equilibration_strain / eps, f.equilibration_time);
  dem::StrainWindow w = dem::EffectiveWindow(f, eps * t_eq);

  LammpsDeck deck;
  const int nside = static_cast<int>(std::lround(std::cbrt(static_cast<double>(f.particles))));
  const int natoms = nside * nside * nside;
  // <d^3> for d uniform in [0.9, 1.1]: (1.1^4 - 0.9^4) / (4 * 0.2).
  const double mean_d3 = (std::pow(1.1, 4) - std::pow(0.9, 4)) / 0.8;
  const double solid = natoms * kPi / 6.0 * mean_d3;
  const auto rates = PrincipalRates(ss ? 0.0 : p.flow.ThetaDeg(), eps);
  if (!ss) {
    // Conventional box at constant volume: edge i scales as exp(d_i t). Stop when the
    // shortest edge reaches min_box_length.
    const double l0 = std::cbrt(solid / o.volume_fraction);
    const double d_min = *std::min_element(rates.begin(), rates.end());
    const double max_strain =
        l0 > o.min_box_length ? std::log(l0 / o.min_box_length) / -d_min * eps : 0.0;
    if (max_strain <= 0.0) {
      throw std::invalid_argument("the box (edge " + Num(l0) +
                                  ") is already below --min-box-length");
    }
    if (w.end > max_strain) {
      const double length = w.end - w.start;
      const dem::StrainWindow asked = w;
      w.end = max_strain;
      w.start = std::max(0.5 * max_strain, max_strain - length);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "LAMMPS has no generalized Kraynik-Reinelt cell: a conventional periodic box "
                    "of %d particles at phi=%.3f reaches only eps_S = %.3g before its shortest "
                    "edge is %.3g diameters; the averaging window eps_S %.3g..%.3g of fidelity "
                    "'%s' is cut to %.3g..%.3g (not a steady state at large strain; use `lode dem "
                    "run` for that, or more particles)",
                    natoms, o.volume_fraction, max_strain, o.min_box_length, asked.start, asked.end,
                    o.fidelity_label.c_str(), w.start, w.end);
      deck.warnings.push_back(buf);
    }
    deck.warnings.push_back(
        "LAMMPS cannot control the pressure of this flow together with fix deform: it runs at "
        "constant volume fraction " +
        Num(o.volume_fraction) + ", so P (and the measured I) follow from phi, not from P_T");
  }
  const double dt = f.timestep;
  const long long n_total = static_cast<long long>(std::ceil(w.end / eps / dt));
  const long long n_window = std::max<long long>(
      f.blocks, n_total - static_cast<long long>(std::ceil(w.start / eps / dt)));
  const long long sample = f.sample_interval;
  long long nb = (n_window / f.blocks + sample - 1) / sample * sample;
  if (nb < sample) nb = sample;
  // fix ave/time averages over the steps ending at multiples of its period: the averaging
  // starts at a multiple of the block length.
  long long npre = std::max<long long>(0, n_total - nb * f.blocks);
  npre = (npre + nb - 1) / nb * nb;
  deck.steps = npre + nb * f.blocks;
  deck.end_strain = eps * dt * static_cast<double>(deck.steps);
  deck.window_start = eps * dt * static_cast<double>(npre);

  std::ostringstream d;
  d << "# LAMMPS input deck written by lode " << lode::Version() << " (`lode lammps export`)\n"
    << "# command: " << o.command << "\n"
    << "# Conventions: " << CommentLines(std::string(lode::Conventions())) << "\n"
    << "# One steady-state point: " << p.Describe() << ", fidelity " << o.fidelity_label << "\n"
    << "# Model of docs/conventions.md §3 (gran/hooke/history kn=kt=1, gamma_n=0.5,\n"
    << "# gamma_t=0.25, dampflag 1, d uniform in [0.9, 1.1]), with LAMMPS density 1 = the DEM's "
       "rho = "
       "1.\n"
    << "# LAMMPS reports the pressure tensor p_ij = -T_ij (compression positive); `lode lammps\n"
    << "# import` turns the LODE_BLOCK lines into a dataset row with T = -p (tension positive).\n";
  for (const auto& warn : deck.warnings) d << "# WARNING: " << warn << "\n";
  d << "# Run: lmp -in THIS_FILE -log log.lammps   (then: lode lammps import log.lammps --out "
       "D.csv)\n\n";

  d << "variable seed equal " << p.seed % 900000000 + 1 << "\n"
    << "variable dt equal " << Num(dt) << "\n"
    << "variable mu equal " << Num(p.mu_s) << "\n"
    << "variable edot equal " << Num(eps) << "   # eps_S = I sqrt(P_T/rho)/<d>\n\n"
    << "units lj\natom_style sphere\ndimension 3\nboundary p p p\ncomm_modify vel yes\nnewton "
       "off\n";
  if (!o.lammps_data.empty()) {
    d << "read_data " << o.lammps_data << "\n";
  } else {
    d << "lattice sc $(1.0/1.2^3)\n"
      << "region box " << (ss ? "prism" : "block") << " 0 " << nside << " 0 " << nside << " 0 "
      << nside << (ss ? " 0 0 0" : "") << " units lattice\n"
      << "create_box 1 box\ncreate_atoms 1 box\n"
      << "displace_atoms all random 0.04 0.04 0.04 ${seed} units box\n"
      << "variable drand atom 0.9+0.2*random(0,1,${seed})\n"
      << "set group all diameter v_drand\nset group all density 1.0\n"
      << "velocity all create 0.01 ${seed} dist gaussian mom yes rot no\n";
  }
  d << "pair_style gran/hooke/history 1.0 1.0 0.5 0.25 ${mu} 1\npair_coeff * *\n"
    << "neighbor 0.25 bin\nneigh_modify delay 0 every 1 check yes\ntimestep ${dt}\n"
    << "fix integ all nve/sphere\n"
    << "# grain volume = mass (density 1)\nvariable vatom atom mass\ncompute vsum all reduce sum "
       "v_vatom\n"
    << "variable phinow equal c_vsum/vol\n"
    << "compute cn all contact/atom\ncompute cnave all reduce ave c_cn\n"
    << "thermo 1000\nthermo_style custom step v_phinow ke press vol\nthermo_modify norm no\n";
  if (o.lammps_data.empty()) {
    d << "# stage 1: random packing, compressed isotropically to phi0 = 0.52 and relaxed\n"
      << "run 0 post no\nvariable L0 equal (c_vsum/0.52)^(1.0/3.0)\nvariable L0f equal ${L0}\n"
      << "fix comp all deform 1 x final 0 ${L0f} y final 0 ${L0f} z final 0 ${L0f} remap x units "
         "box\n"
      << "run " << o.setup_steps << "\nunfix comp\nrun " << o.setup_steps / 2 << "\n";
    if (!ss) {
      d << "# stage 2: to the flow's volume fraction\n"
        << "variable L1 equal (c_vsum/" << Num(o.volume_fraction) << ")^(1.0/3.0)\n"
        << "variable L1f equal ${L1}\n"
        << "fix comp all deform 1 x final 0 ${L1f} y final 0 ${L1f} z final 0 ${L1f} remap x units "
           "box\n"
        << "run " << std::max(10, o.setup_steps / 4) << "\nunfix comp\n";
    }
  }
  d << "\n# flow: " << p.flow.Label() << "\nreset_timestep 0\n"
    << "compute tdef all temp/deform\ncompute ptot all pressure tdef\n";
  std::string pressure_control;
  if (ss) {
    const double gamma_dot = 2.0 * eps;  // eps_S = gamma_dot / 2 in simple shear
    d << "variable gdot equal " << Num(gamma_dot) << "\n"
      << "velocity all ramp vx 0.0 $(v_gdot*ly) y $(ylo) $(yhi) sum yes units box\n"
      << "fix flow all deform 1 xy erate ${gdot} remap v flip yes\n"
      << "unfix integ\n"
      << "# pressure: Nose-Hoover (fix nph/sphere iso), not the DEM's Berendsen barostat, which\n"
      << "# LAMMPS refuses on a triclinic box (fix press/berendsen)\n"
      << "fix integ all nph/sphere iso " << Num(f.target_pressure) << " " << Num(f.target_pressure)
      << " " << Num(o.barostat_damping) << " dilate all\n"
      << "fix_modify integ temp tdef press ptot\n";
    pressure_control = "nph-iso";
  } else {
    d << "variable ex equal " << Num(rates[0]) << "\nvariable ey equal " << Num(rates[1])
      << "\nvariable ez equal " << Num(rates[2]) << "\n"
      << "velocity all ramp vx $(-v_ex*lx/2) $(v_ex*lx/2) x $(xlo) $(xhi) sum yes units box\n"
      << "velocity all ramp vy $(-v_ey*ly/2) $(v_ey*ly/2) y $(ylo) $(yhi) sum yes units box\n"
      << "velocity all ramp vz $(-v_ez*lz/2) $(v_ez*lz/2) z $(zlo) $(zhi) sum yes units box\n"
      << "fix flow all deform 1 x trate ${ex} y trate ${ey} z trate ${ez} remap v\n";
    pressure_control = "constant-volume";
  }
  d << "variable epsS equal ${edot}*step*${dt}\n"
    << "thermo_style custom step v_epsS v_phinow c_ptot c_ptot[1] c_ptot[2] c_ptot[3] c_ptot[4] lx "
       "ly lz\n"
    << "fix avg all ave/time " << sample << " " << nb / sample << " " << nb
    << " c_ptot[1] c_ptot[2] c_ptot[3] c_ptot[4] c_ptot[5] c_ptot[6] v_phinow c_cnave\n";
  d << "print \"LODE_INPUT flow=" << (ss ? "simple-shear" : p.flow.Label())
    << " theta_deg=" << Num(ss ? 0.0 : p.flow.ThetaDeg()) << " mu_s=" << Num(p.mu_s)
    << " inertial_number_target=" << Num(p.inertial_number) << " strain_rate=" << Num(eps)
    << " target_pressure=" << Num(f.target_pressure) << " pressure_control=" << pressure_control
    << " seed=" << p.seed << " fidelity=" << o.fidelity_label << " point_id=" << p.id
    << " blocks=" << f.blocks << " block_steps=" << nb << " dt=" << Num(dt)
    << " phi_flow=" << (ss ? std::string("barostat") : Num(o.volume_fraction)) << "\"\n";
  if (npre > 0) d << "run " << npre << "\n";
  d << "variable b loop " << f.blocks << "\nlabel lode_block\nrun " << nb << "\n"
    << "print \"LODE_BLOCK block=$b step=$(step) strain=$(v_epsS:%.10g) natoms=$(atoms) "
       "pxx=$(f_avg[1]:%.12g) pyy=$(f_avg[2]:%.12g) pzz=$(f_avg[3]:%.12g) "
       "pxy=$(f_avg[4]:%.12g) pxz=$(f_avg[5]:%.12g) pyz=$(f_avg[6]:%.12g) "
       "phi=$(f_avg[7]:%.10g) coordination=$(f_avg[8]:%.10g)\"\n"
    << "next b\njump SELF lode_block\nprint \"LODE_END step=$(step)\"\n";
  deck.text = d.str();
  return deck;
}

}  // namespace lode::sweep
