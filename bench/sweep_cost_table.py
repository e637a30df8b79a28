#!/usr/bin/env python3
"""Measured cost of a sweep's finished rows against its dry-run estimate, per inertial number.

    lode sweep --config CFG.json --out /tmp/none.csv --dry-run > dry.txt
    python3 bench/sweep_cost_table.py DATA.csv dry.txt

Prints a Markdown table (docs/sweeps.md, "Reference dataset"): for each I, the finished rows
out of the grid's points, the particle-steps the rows took against the dry-run estimate for the
same points, the rows' wall seconds (one thread each) and the throughput they reached, and the
strain at which the error-targeted runs stopped. Standard library only.
"""
import csv
import sys
from collections import defaultdict


def read_dry_run(path):
    """point id -> (I, estimated particle-steps) from the rows of a `--dry-run` table."""
    estimate = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            fields = line.split()
            if len(fields) < 9 or line.startswith("#") or not fields[0].isdigit():
                continue
            estimate[fields[1]] = (float(fields[4]), float(fields[8]))
    return estimate


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__.strip().splitlines()[0] + "\nusage: sweep_cost_table.py DATA.csv DRY.txt")
    estimate = read_dry_run(argv[2])
    if not estimate:
        sys.exit(f"{argv[2]}: no dry-run rows")
    grid = defaultdict(int)
    for inertial, _ in estimate.values():
        grid[inertial] += 1
    done = defaultdict(lambda: {"rows": 0, "steps": 0.0, "est": 0.0, "wall": 0.0, "strain": []})
    with open(argv[1], encoding="utf-8", newline="") as f:
        for row in csv.DictReader(f):
            if row.get("status", "ok") not in ("", "ok") or row["point_id"] not in estimate:
                continue
            inertial, est = estimate[row["point_id"]]
            d = done[inertial]
            d["rows"] += 1
            d["steps"] += float(row["particles"]) * float(row["steps"])
            d["est"] += est
            d["wall"] += float(row["wall_seconds"])
            dt = row.get("fidelity_knobs_timestep", "")
            if dt:  # eps_S at the end: steps x dt x eps_S rate
                d["strain"].append(float(row["steps"]) * float(dt) * float(row["strain_rate"]))
    print("| I | rows / grid | particle-steps measured | estimated | measured / estimated "
          "| wall s (sum) | particle-steps/s | end strain (mean) |")
    print("|---|---|---|---|---|---|---|---|")
    total = {"rows": 0, "steps": 0.0, "est": 0.0, "wall": 0.0}
    for inertial in sorted(grid):
        d = done.get(inertial)
        if not d:
            print(f"| {inertial:g} | 0 / {grid[inertial]} | – | – | – | – | – | – |")
            continue
        for k in total:
            total[k] += d[k]
        strain = sum(d["strain"]) / len(d["strain"]) if d["strain"] else float("nan")
        print(f"| {inertial:g} | {d['rows']} / {grid[inertial]} | {d['steps']:.3g} | {d['est']:.3g} "
              f"| {d['steps'] / d['est']:.2f} | {d['wall']:.0f} | {d['steps'] / d['wall']:.3g} "
              f"| {strain:.2f} |")
    if total["rows"]:
        print(f"| all | {total['rows']} / {sum(grid.values())} | {total['steps']:.3g} "
              f"| {total['est']:.3g} | {total['steps'] / total['est']:.2f} | {total['wall']:.0f} "
              f"| {total['steps'] / total['wall']:.3g} | |")


if __name__ == "__main__":
    main(sys.argv)
