#!/usr/bin/python3
"""The scatter of mu across seeds against the standard errors the runs state
(bench/seed_scatter.sh, docs/accuracy.md).

    /usr/bin/python3 bench/seed_scatter.py [--mu-s M] [--fidelity NAME] [--window A:B]
                                           [--split A:B:C] A.csv [B.csv ...]

Rows of the datasets with status ok (and the given mu_s and fidelity) are grouped by (flow,
theta_D, I target); a group needs two or more seeds. Per group: the inverse-variance mean, the
chi-square of the seeds about it with their stated errors (dof = seeds - 1), the sample
standard deviation of mu and the root-mean-square stated error. If the stated errors are
right, chi2/dof is 1 on average, and the pooled sqrt(chi2/dof) (the factor by which the stated
errors would have to grow) is 1 within about 1/sqrt(2 dof). The same is given for theta_sigma.

--window A:B re-averages every run over the fixed strain window eps_S in [A, B] of its own time
series (B may be "end") instead of taking the values its record states: mu and theta_sigma of
the mean stress of the series rows in the window, with standard errors from the statistical
inefficiency of the row values (Geyer's initial monotone sequence, as lode's runs compute it,
dem/include/lode/dem/equilibration.hpp). The series is found as a sweep leaves it,
DATASET.csv.work/POINT_ID/record.series.csv. This separates what the averaging window does
from what the detected start does.

--split A:B:C compares, within each run, the windows [A, B] and [B, C] of its series (C may be
"end"), each as --window computes it: the mean over the runs of z^2 = (mu_1 - mu_2)^2 /
(se_1^2 + se_2^2) is 1 when the errors are right (below 1 when the windows are correlated), and
larger when g misses correlation on windows that short.
"""
import argparse
import csv
import math
import os
import sys


def inefficiency(x):
    """Statistical inefficiency g >= 1 (Geyer's initial monotone positive sequence)."""
    import numpy as np
    x = np.asarray(x, float) - np.mean(x)
    n = len(x)
    if n < 4:
        return 1.0
    f = np.fft.rfft(x, 2 * n)
    c = np.fft.irfft(f * np.conj(f))[:n] / n
    if c[0] <= 0:
        return 1.0
    rho = c / c[0]
    total, cap = 0.0, float("inf")
    for k in range((n - 1) // 2):
        pair = min(rho[2 * k] + rho[2 * k + 1], cap)
        if pair <= 0:
            break
        cap = pair
        total += pair
    return max(1.0, 2.0 * total - 1.0)


def window_values(dataset, row, start, end):
    """mu, its error, theta_sigma (deg) and its error over [start, end] of a run's series."""
    import numpy as np
    path = os.path.join(dataset + ".work", row["point_id"], "record.series.csv")
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    col = {h: data[:, i] for i, h in enumerate(header)}
    keep = (col["strain"] >= start) & (col["strain"] <= end)
    if keep.sum() < 8:
        raise SystemExit("%s: fewer than 8 series rows in the window %g-%g" % (path, start, end))

    def error_of_mean(x):
        x = x[keep]
        return math.sqrt(np.var(x, ddof=1) * inefficiency(x) / len(x))

    s = {k: col["s_" + k][keep].mean() for k in ("xx", "yy", "zz", "xy", "xz", "yz")}
    t = np.array([[s["xx"], s["xy"], s["xz"]], [s["xy"], s["yy"], s["yz"]],
                  [s["xz"], s["yz"], s["zz"]]])
    pressure = -np.trace(t) / 3.0
    dev = t + pressure * np.eye(3)
    j2 = 0.5 * np.sum(dev * dev)
    j3 = np.linalg.det(dev)
    sin3 = max(-1.0, min(1.0, 1.5 * math.sqrt(3.0) * j3 / j2 ** 1.5)) if j2 > 0 else 0.0
    theta = math.degrees(math.asin(sin3) / 3.0)
    return (math.sqrt(j2) / pressure, error_of_mean(col["mu"]), theta,
            error_of_mean(col["theta_sigma_deg"]))


def strain_bounds(text):
    """"A:B" or "A:B:C" as floats; a last bound "end" is infinity."""
    parts = text.split(":")
    return [float("inf") if i == len(parts) - 1 and v == "end" else float(v)
            for i, v in enumerate(parts)]


def selected_rows(datasets, mu_s, fidelity):
    """(dataset path, row) of every ok row at the given mu_s and fidelity (None: any)."""
    for path in datasets:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if r.get("status", "ok") not in ("", "ok"):
                    continue
                if mu_s is not None and abs(float(r["mu_s"]) - mu_s) > 1e-12:
                    continue
                if fidelity and r.get("fidelity") != fidelity:
                    continue
                yield path, r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mu-s", type=float)
    ap.add_argument("--fidelity")
    ap.add_argument("--window", help="A:B, re-average each run over eps_S in [A, B] (B: end)")
    ap.add_argument("--split", help="A:B:C, within-run test of the windows [A, B] and [B, C]")
    ap.add_argument("datasets", nargs="+")
    a = ap.parse_args()
    if a.split:
        lo, mid, hi = strain_bounds(a.split)
        z2 = []
        for path, r in selected_rows(a.datasets, a.mu_s, a.fidelity):
            m1, e1, _, _ = window_values(path, r, lo, mid)
            m2, e2, _, _ = window_values(path, r, mid, hi)
            z2.append((m1 - m2) ** 2 / (e1 * e1 + e2 * e2))
        if not z2:
            print("No runs.")
            return 1
        print("Windows %g-%g against %g-%s within %d runs: mean z² = %.2f (1 if the errors are "
              "right)." % (lo, mid, mid, "end" if hi == float("inf") else "%g" % hi, len(z2),
                           sum(z2) / len(z2)))
        return 0
    window = strain_bounds(a.window) if a.window else None
    groups = {}
    for path, r in selected_rows(a.datasets, a.mu_s, a.fidelity):
        shear = r["flow"] == "simple-shear"
        key = (1 if shear else 0, float(r["lode_angle_rate_deg"]),
               float(r["inertial_number_target"]))
        if window:
            mu, mu_err, theta, theta_err = window_values(path, r, *window)
            r = dict(r, mu=mu, mu_stderr=mu_err, lode_angle_stress_deg=theta,
                     lode_angle_stress_stderr_deg=theta_err)
        groups.setdefault(key, {})[int(r["seed"])] = r  # one row per seed
    print("| flow | I | seeds | μ (weighted mean) | sample sd of μ | rms stated σ | χ²/dof (μ) "
          "| χ²/dof (θ_σ) |")
    print("|---|---|---|---|---|---|---|---|")
    total = {"mu": [0.0, 0], "theta": [0.0, 0]}

    def chi2(rows, value, error):
        pairs = [(float(r[value]), float(r[error])) for r in rows]
        w = [1.0 / (e * e) for _, e in pairs]
        mean = sum(wi * v for wi, (v, _) in zip(w, pairs)) / sum(w)
        return mean, sum(((v - mean) / e) ** 2 for v, e in pairs), pairs

    for key in sorted(groups):
        rows = list(groups[key].values())
        if len(rows) < 2:
            continue
        dof = len(rows) - 1
        mean, c2, pairs = chi2(rows, "mu", "mu_stderr")
        values = [v for v, _ in pairs]
        avg = sum(values) / len(values)
        sd = math.sqrt(sum((v - avg) ** 2 for v in values) / dof)
        rms = math.sqrt(sum(e * e for _, e in pairs) / len(pairs))
        total["mu"][0] += c2
        total["mu"][1] += dof
        _, c2t, _ = chi2(rows, "lode_angle_stress_deg", "lode_angle_stress_stderr_deg")
        total["theta"][0] += c2t
        total["theta"][1] += dof
        flow = "simple shear" if key[0] else ("θ_D = %+g°" % key[1]).replace("-", "−")
        print("| %s | %g | %s | %.4f | %.4f | %.4f | %.2f | %.2f |" % (
            flow, key[2], ",".join(str(s) for s in sorted(groups[key])), mean, sd, rms,
            c2 / dof, c2t / dof))
    print("")
    for name, label in (("mu", "μ"), ("theta", "θ_σ")):
        c2, dof = total[name]
        if dof == 0:
            print("No group with two seeds.")
            return 1
        print("Pooled over the groups, %s: χ² = %.1f for %d dof (χ²/dof = %.2f); the stated "
              "errors would have to grow by sqrt(χ²/dof) = %.2f ± %.2f." % (
                  label, c2, dof, c2 / dof, math.sqrt(c2 / dof),
                  math.sqrt(c2 / dof) / math.sqrt(2.0 * dof)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
