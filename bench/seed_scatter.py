#!/usr/bin/python3
"""The scatter of mu across seeds against the standard errors the runs state
(bench/seed_scatter.sh, docs/accuracy.md).

    /usr/bin/python3 bench/seed_scatter.py [--mu-s M] [--fidelity NAME] A.csv [B.csv ...]

Rows of the datasets with status ok (and the given mu_s and fidelity) are grouped by (flow,
theta_D, I target); a group needs two or more seeds. Per group: the inverse-variance mean, the
chi-square of the seeds about it with their stated errors (dof = seeds - 1), the sample
standard deviation of mu and the root-mean-square stated error. If the stated errors are
right, chi2/dof is 1 on average, and the pooled sqrt(chi2/dof) (the factor by which the stated
errors would have to grow) is 1 within about 1/sqrt(2 dof). The same is given for theta_sigma.
"""
import argparse
import csv
import math
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mu-s", type=float)
    ap.add_argument("--fidelity")
    ap.add_argument("datasets", nargs="+")
    a = ap.parse_args()
    groups = {}
    for path in a.datasets:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if r.get("status", "ok") not in ("", "ok"):
                    continue
                if a.mu_s is not None and abs(float(r["mu_s"]) - a.mu_s) > 1e-12:
                    continue
                if a.fidelity and r.get("fidelity") != a.fidelity:
                    continue
                shear = r["flow"] == "simple-shear"
                key = (1 if shear else 0, float(r["lode_angle_rate_deg"]),
                       float(r["inertial_number_target"]))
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
