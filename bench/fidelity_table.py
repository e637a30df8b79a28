#!/usr/bin/python3
"""Table and plot of the fidelity trade (bench/fidelity.sh): per preset, the cost of its points
(particle-steps, which do not depend on the machine's load, and wall time) and the error of
mu, Psi = mu_TXE/mu_TXC and theta_sigma against a reference dataset.

    /usr/bin/python3 bench/fidelity_table.py --reference REF.csv --out PREFIX A.csv B.csv ...

Writes PREFIX.md (markdown table) and PREFIX.png (particle-steps vs error). Errors: mu and Psi in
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
    lines.append("| preset | N | P_T | points | particle-steps | wall time (s, sum) | max err mu (%) | mean err mu (%) "
                 "| err Psi (%) | max err theta_sigma (deg) |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|")
    summary = []
    for path in a.datasets + [a.reference]:
        side, pts = load(path)
        knobs = json.loads(side["fidelity_knobs"]) if isinstance(side["fidelity_knobs"], str) else side["fidelity_knobs"]
        wall = sum(float(r["wall_seconds"]) for r in pts.values())
        psteps = sum(float(r["steps"]) * float(r["particles"]) for r in pts.values())
        # Each error with the standard error of the difference (the run's and the reference's
        # block standard errors combined), for the error bars of the figure.
        emu, eth, epsi = [], [], []
        smu, sth, spsi = [], [], []
        for key, r in pts.items():
            if key not in ref:
                continue
            m0 = float(ref[key]["mu"])
            emu.append(100.0 * abs(float(r["mu"]) - m0) / m0)
            smu.append(100.0 * math.hypot(float(r["mu_stderr"]), float(ref[key]["mu_stderr"])) / m0)
            eth.append(abs(float(r["lode_angle_stress_deg"]) - float(ref[key]["lode_angle_stress_deg"])))
            sth.append(math.hypot(float(r["lode_angle_stress_stderr_deg"]),
                                  float(ref[key]["lode_angle_stress_stderr_deg"])))
        for (ss, th, inertial, mu_s) in pts:
            if ss or th != -30.0:
                continue
            p, sp = psi(pts, inertial, mu_s)
            p0, sp0 = psi(ref, inertial, mu_s)
            if p is not None and p0 is not None:
                epsi.append(100.0 * abs(p - p0) / p0)
                spsi.append(100.0 * math.hypot(sp, sp0) / p0)
        is_ref = path == a.reference
        name = side["fidelity"] + (" (reference)" if is_ref else "")
        f = lambda v: "%.2f" % v
        lines.append("| %s | %s | %g | %d | %.3g | %.1f | %s | %s | %s | %s |" % (
            name, knobs.get("particles", "?"), knobs.get("target_pressure", float("nan")), len(pts),
            psteps, wall,
            f(max(emu)) if emu and not is_ref else "-", f(sum(emu) / len(emu)) if emu and not is_ref else "-",
            f(max(epsi)) if epsi and not is_ref else "-", f(max(eth)) if eth and not is_ref else "-"))
        if not is_ref:
            def worst(err, se):  # the largest error and the standard error at that point
                if not err:
                    return float("nan"), float("nan")
                k = max(range(len(err)), key=lambda i: err[i])
                return err[k], se[k]
            summary.append((name, psteps, worst(emu, smu), worst(epsi, spsi), worst(eth, sth)))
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
        import matplotlib.ticker
    except ImportError:
        print("fidelity_table.py: matplotlib missing (apt-get install python3-matplotlib); no plot",
              file=sys.stderr)
        return 0
    # The report's style (tools/plot.py): journal column fonts, one colour and marker per
    # preset, error bars of one standard error, text kept as text in SVG, nothing clipped.
    plt.rcParams.update({"font.size": 8, "axes.labelsize": 8, "legend.fontsize": 6.5,
                         "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.markersize": 4,
                         "svg.fonttype": "none"})
    markers = ["o", "s", "^", "D", "v", "P", "X"]
    fig, axes = plt.subplots(1, 3, figsize=(7.0, 2.5), constrained_layout=True)
    for ax, k, label in zip(axes, range(3), ("largest error of $\\mu$ (%)",
                                             "largest error of $\\Psi$ (%)",
                                             "largest error of $\\theta_\\sigma$ (deg)")):
        for n, (name, psteps, *errs) in enumerate(summary):
            value, se = errs[k]
            # An error is >= 0: the bar stops at the axis, and a point on it is drawn whole.
            ax.errorbar([psteps], [value], yerr=[[min(se, value)], [se]],
                        fmt=markers[n % len(markers)], color="C%d" % (n % 10), capsize=2,
                        elinewidth=0.8, label=name, clip_on=False, zorder=3)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())  # no crowded labels
        ax.margins(x=0.25)
        ax.set_xlabel("particle-steps of the points")
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0)
        ax.grid(True, lw=0.3, alpha=0.5)
    axes[0].legend(frameon=False)
    fig.suptitle("Fidelity trade against the %s reference (error bars: 1 standard error of the "
                 "difference)" % ref_side["fidelity"], fontsize=7.5)
    fig.savefig(a.out + ".png", dpi=200, bbox_inches="tight", pad_inches=0.03)
    print("wrote %s.md and %s.png" % (a.out, a.out), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
