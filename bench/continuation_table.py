#!/usr/bin/python3
"""Per-point comparison of the sweeps of bench/continuation_compare.sh (fresh, continued,
relaxed): particle-steps (the cost, independent of machine load), the detected start and the
end of the averaged window, mu with its 1 sigma, and mu's difference from the fresh run in
combined sigma. Prints a Markdown table; usage: continuation_table.py OUTDIR."""
import csv
import math
import os
import sys


def rows(path):
    if not os.path.exists(path):
        return {}
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r.get("status", "ok") not in ("", "ok"):
                continue
            key = (r["flow"], r["lode_angle_rate_deg"], float(r["inertial_number_target"]))
            out[key] = r
    return out


def main():
    d = sys.argv[1]
    runs = {v: rows(os.path.join(d, v + ".csv")) for v in ("fresh", "continued", "relaxed")}
    print("| flow | I | run | particle-steps | vs fresh | detected start | window end | stop | mu | vs fresh (sigma) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    totals = {v: 0.0 for v in runs}
    common = sorted(set.intersection(*(set(r) for r in runs.values())) if all(runs.values()) else set(),
                    key=lambda k: (k[0], float(k[1] or 0), -k[2]))
    for key in sorted(runs["fresh"], key=lambda k: (k[0], float(k[1] or 0), -k[2])):
        f = runs["fresh"][key]
        cost_f = float(f["particles"]) * float(f["steps"])
        for v in ("fresh", "continued", "relaxed"):
            r = runs[v].get(key)
            if r is None:
                continue
            cost = float(r["particles"]) * float(r["steps"])
            if key in common:
                totals[v] += cost
            start = float(r["window_start_detected"] or "nan")
            end = start + float(r["strain_window"] or "nan")
            mu, s = float(r["mu"]), float(r["mu_stderr"])
            dz = (mu - float(f["mu"])) / math.hypot(s, float(f["mu_stderr"])) if v != "fresh" else 0.0
            flow = "simple shear" if key[0] == "simple-shear" else "θ_D = %s°" % key[1]
            print("| %s | %g | %s | %.3g | %.2f | %.2f | %.2f | %s | %.4f ± %.4f | %s |" % (
                flow, key[2], v, cost, cost / cost_f, start, end, r.get("stop_reason", ""), mu, s,
                "" if v == "fresh" else "%+.1f" % dz))
    if common:
        print()
        print("Points in all three runs: %d; particle-steps: %s" % (
            len(common), ", ".join("%s %.3g (%.2f)" % (v, t, t / totals["fresh"]) for v, t in totals.items())))


if __name__ == "__main__":
    main()
