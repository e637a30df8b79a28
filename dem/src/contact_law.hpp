#pragma once
// The contact law as an inline evaluator (the "pair style" of the engine): Hookean normal and
// tangential springs with viscous damping, shear history and a Coulomb cap, term by term as
// LAMMPS `pair_style gran/hooke/history kn kt gamma_n gamma_t mu_s 1` (docs/conventions.md §3;
// the formulas are in lode/dem/contact.hpp). The pair loop (force_pass.cpp) finds touching
// pairs and accumulates what this returns; the law itself knows nothing of lists or threads.
//
// Template parameters, fixed per force pass so the loop carries no run-time branches:
//   kFriction  mu_s > 0: tangential force, history and torques (else normal force only)
//   kFull      contact-velocity mode: full (v_ij = c_i - c_j + L r_ij, LAMMPS `remap v`) or
//              peculiar (v_ij = c_i - c_j, `remap x`)
//   kUpdate    real step: the history is incremented by w dt and projected; false in the
//              LAMMPS set-up pass (history read, Coulomb reset still applied)

#include <cmath>

namespace lode::dem::detail {

// Coefficients of the law, copied once per force pass.
struct ContactCoefficients {
  double kn, kt, gamma_n, gamma_t, mu, dt;
  double gt_over_kt;  // gamma_t / kt (LAMMPS divides each component by kt)
};

// Geometry of a touching pair: r_ij = x_i - x_j - H n (d), |r| < R_i + R_j.
struct PairGeometry {
  double dx, dy, dz;       // r_ij
  double r, rinv, rsqinv;  // |r|, 1/|r|, 1/|r|^2
  double radi, radj;       // R_i, R_j
  double overlap;          // R_i + R_j - |r|
};

// What the pair contributes: force on i (j gets the opposite) and the torque factor tor with
// torque_i = -R_i tor, torque_j = -R_j tor (both -R n x F_t).
struct PairForce {
  double fx, fy, fz;
  double tor1 = 0, tor2 = 0, tor3 = 0;
};

// The relative translational velocity v_ij of the contact-velocity mode. l: velocity gradient,
// row-major.
template <bool Full>
[[gnu::always_inline]] inline void RelativeVelocity(const double* ci, const double* cj,
                                                    const double* l, const PairGeometry& g,
                                                    double* vr) {
  vr[0] = ci[0] - cj[0];
  vr[1] = ci[1] - cj[1];
  vr[2] = ci[2] - cj[2];
  if constexpr (Full) {
    vr[0] += l[0] * g.dx + l[1] * g.dy + l[2] * g.dz;
    vr[1] += l[3] * g.dx + l[4] * g.dy + l[5] * g.dz;
    vr[2] += l[6] * g.dx + l[7] * g.dy + l[8] * g.dz;
  }
}

// Force (and, with friction, torque factor and history update) of one touching pair.
// vr: relative velocity (RelativeVelocity); mi, mj: masses; wi, wj: spins (read only with
// friction); shear: the pair's history s, updated in place (only with friction).
template <bool Friction, bool Update>
[[gnu::always_inline]] inline PairForce EvaluateContact(const ContactCoefficients& k,
                                                        const PairGeometry& g, const double* vr,
                                                        double mi, double mj, const double* wi,
                                                        const double* wj, double* shear) {
  const double delx = g.dx, dely = g.dy, delz = g.dz, rinv = g.rinv, rsqinv = g.rsqinv;
  const double vnnr = vr[0] * delx + vr[1] * dely + vr[2] * delz;
  const double meff = mi * mj / (mi + mj);
  const double damp = meff * k.gamma_n * vnnr * rsqinv;
  const double ccel = k.kn * g.overlap * rinv - damp;
  PairForce out{delx * ccel, dely * ccel, delz * ccel};
  if constexpr (Friction) {
    const double vn1 = delx * vnnr * rsqinv;
    const double vn2 = dely * vnnr * rsqinv;
    const double vn3 = delz * vnnr * rsqinv;
    const double vt1 = vr[0] - vn1;
    const double vt2 = vr[1] - vn2;
    const double vt3 = vr[2] - vn3;
    const double wr1 = (g.radi * wi[0] + g.radj * wj[0]) * rinv;
    const double wr2 = (g.radi * wi[1] + g.radj * wj[1]) * rinv;
    const double wr3 = (g.radi * wi[2] + g.radj * wj[2]) * rinv;
    const double vtr1 = vt1 - (delz * wr2 - dely * wr3);
    const double vtr2 = vt2 - (delx * wr3 - delz * wr1);
    const double vtr3 = vt3 - (dely * wr1 - delx * wr2);
    if constexpr (Update) {
      shear[0] += vtr1 * k.dt;
      shear[1] += vtr2 * k.dt;
      shear[2] += vtr3 * k.dt;
    }
    // Only "is the spring non-zero" matters (s0 != 0), so the squared norm suffices.
    const double shrmag2 = shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2];
    if constexpr (Update) {
      // Projection onto the tangent plane, no rescale.
      const double rsht = (shear[0] * delx + shear[1] * dely + shear[2] * delz) * rsqinv;
      shear[0] -= rsht * delx;
      shear[1] -= rsht * dely;
      shear[2] -= rsht * delz;
    }
    double fs1 = -(k.kt * shear[0] + meff * k.gamma_t * vtr1);
    double fs2 = -(k.kt * shear[1] + meff * k.gamma_t * vtr2);
    double fs3 = -(k.kt * shear[2] + meff * k.gamma_t * vtr3);
    const double fs2sum = fs1 * fs1 + fs2 * fs2 + fs3 * fs3;
    const double fn = k.mu * std::fabs(ccel * g.r);
    if (fs2sum > fn * fn) {
      if (shrmag2 != 0.0) {
        // Coulomb cap with the spring reset so that spring + dashpot give the capped force;
        // a zero spring (s0 = 0) gives no tangential force at all (the LAMMPS rule).
        const double ratio = fn / std::sqrt(fs2sum);
        const double gk = meff * k.gt_over_kt;  // dashpot / spring
        const double d1 = gk * vtr1, d2 = gk * vtr2, d3 = gk * vtr3;
        shear[0] = ratio * (shear[0] + d1) - d1;
        shear[1] = ratio * (shear[1] + d2) - d2;
        shear[2] = ratio * (shear[2] + d3) - d3;
        fs1 *= ratio;
        fs2 *= ratio;
        fs3 *= ratio;
      } else {
        fs1 = fs2 = fs3 = 0.0;
      }
    }
    out.fx += fs1;
    out.fy += fs2;
    out.fz += fs3;
    out.tor1 = rinv * (dely * fs3 - delz * fs2);
    out.tor2 = rinv * (delz * fs1 - delx * fs3);
    out.tor3 = rinv * (delx * fs2 - dely * fs1);
  }
  return out;
}

}  // namespace lode::dem::detail
