#!/usr/bin/python3
"""Table and plot of the fidelity trade (bench/fidelity.sh): per preset, the wall time of its
points and the error of mu, Psi = mu_TXE/mu_TXC and theta_sigma against a reference dataset.

    /usr/bin/python3 bench/fidelity_table.py --reference REF.csv --out PREFIX A.csv B.csv ...

Writes PREFIX.md (markdown table) and PREFIX.png (wall time vs error). Errors: mu and Psi in
% of the reference value (largest over the points, and the mean); theta_sigma in degrees
(largest absolute difference). The reference's own standard error is printed next to it, so a
difference below ~2 reference standard errors is not resolved.
"""
import argparse
import csv
import json
import math
import os
import sys


def load(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status", "ok") in ("", "ok")]
    side_path = path[:-4] + ".json" if path.endswith(".csv") else path + ".json"
    if not os.path.exists(side_path):  # the older name DATA.csv.json
        side_path = path + ".json"
    with open(side_path) as f:  # the sidecar DATA.json
        side = json.load(f)
    pts = {}
    for r in rows:
        key = (r["flow"] == "simple-shear", float(r["lode_angle_rate_deg"]),
               float(r["inertial_number_target"]), float(r["mu_s"]))
        pts[key] = r
    return side, pts


def psi(pts, inertial, mu_s):
    txc = pts.get((False, -30.0, inertial, mu_s))
    txe = pts.get((False, 30.0, inertial, mu_s))
    if not txc or not txe:
        return None, None
    a, b = float(txc["mu"]), float(txe["mu"])
    ea, eb = float(txc["mu_stderr"]), float(txe["mu_stderr"])
    v = b / a
    return v, v * math.hypot(ea / a, eb / b)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reference", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("datasets", nargs="+")
    a = ap.parse_args()
    ref_side, ref = load(a.reference)
    lines = []
    lines.append("| preset | N | P_T | points | wall time (s, sum) | max err mu (%) | mean err mu (%) "
                 "| err Psi (%) | max err theta_sigma (deg) |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    summary = []
    for path in a.datasets + [a.reference]:
        side, pts = load(path)
        knobs = json.loads(side["fidelity_knobs"]) if isinstance(side["fidelity_knobs"], str) else side["fidelity_knobs"]
        wall = sum(float(r["wall_seconds"]) for r in pts.values())
        emu, eth, epsi = [], [], []
        for key, r in pts.items():
            if key not in ref:
                continue
            m0 = float(ref[key]["mu"])
            emu.append(100.0 * abs(float(r["mu"]) - m0) / m0)
            eth.append(abs(float(r["lode_angle_stress_deg"]) - float(ref[key]["lode_angle_stress_deg"])))
        for (ss, th, inertial, mu_s) in pts:
            if ss or th != -30.0:
                continue
            p, _ = psi(pts, inertial, mu_s)
            p0, _ = psi(ref, inertial, mu_s)
            if p is not None and p0 is not None:
                epsi.append(100.0 * abs(p - p0) / p0)
        is_ref = path == a.reference
        name = side["fidelity"] + (" (reference)" if is_ref else "")
        f = lambda v: "%.2f" % v
        lines.append("| %s | %s | %g | %d | %.1f | %s | %s | %s | %s |" % (
            name, knobs.get("particles", "?"), knobs.get("target_pressure", float("nan")), len(pts), wall,
            f(max(emu)) if emu and not is_ref else "-", f(sum(emu) / len(emu)) if emu and not is_ref else "-",
            f(max(epsi)) if epsi and not is_ref else "-", f(max(eth)) if eth and not is_ref else "-"))
        if not is_ref:
            summary.append((name, wall, max(emu) if emu else float("nan"),
                            max(epsi) if epsi else float("nan"), max(eth) if eth else float("nan")))
    # The reference's own noise, for reading the table.
    se = [100.0 * float(r["mu_stderr"]) / float(r["mu"]) for r in ref.values()]
    lines.append("")
    lines.append("Reference standard error of mu: %.2f %% (mean over its %d points). Machine: %s, %s cores." % (
        sum(se) / len(se) if se else float("nan"), len(ref), ref_side.get("machine", {}).get("cpu", "?")
        if isinstance(ref_side.get("machine"), dict) else "?",
        ref_side.get("machine", {}).get("cores", "?") if isinstance(ref_side.get("machine"), dict) else "?"))
    text = "\n".join(lines) + "\n"
    with open(a.out + ".md", "w") as fh:
        fh.write(text)
    sys.stdout.write(text)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("fidelity_table.py: matplotlib missing (apt-get install python3-matplotlib); no plot",
              file=sys.stderr)
        return 0
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for ax, idx, label in zip(axes, (2, 3, 4), ("max error of mu (%)", "error of Psi (%)",
                                                 "max error of theta_sigma (deg)")):
        for name, wall, *errs in summary:
            ax.plot([wall], [errs[idx - 2]], "o")
            ax.annotate(name, (wall, errs[idx - 2]), textcoords="offset points", xytext=(4, 4))
        ax.set_xscale("log")
        ax.set_xlabel("wall time of the points (s)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fidelity trade vs reference " + ref_side["fidelity"])
    fig.tight_layout()
    fig.savefig(a.out + ".png", dpi=120)
    print("wrote %s.md and %s.png" % (a.out, a.out), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
