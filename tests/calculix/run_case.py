#!/usr/bin/python3
"""Runs lode's UMAT inside CalculiX and compares it with `lode drive` for the same history.

Cases (docs/linking.md "CalculiX"):
  txc    one C3D8 element, every node prescribed: u = E(t) x with E(t) a compressive
         triaxial strain path (axial z, lateral expansion smaller than isochoric, so P grows
         through the UMAT's bulk modulus), two steps at different rates.
  shear  a 3x3x3 block of C3D8 elements sheared between plates: boundary nodes prescribed
         u = (gamma(t) y, 0, 0), the 8 interior nodes free (CalculiX's Newton finds them with
         the UMAT's tangent), two steps at different shear rates.
Both start from an isotropic stress -P0 (*INITIAL CONDITIONS, TYPE=STRESS). The material is
"@ABAQUS_LODE": ccx (built with external-behaviour support, tools/build-ccx-with-lode.sh)
dlopens libLODE.so, here a link to lode's liblode_umat.so, and calls its umat_.

Checks: every integration-point stress at the end of every increment equals the stress
`lode drive` gives at the same time (to the 7 digits ccx prints), the interior nodes of the
shear block sit on the affine field, and ccx ran every increment.
Exit 0 on success, 1 on a mismatch (each printed), 77 (skip) when ccx lacks the support.
"""
import argparse
import csv
import os
import re
import subprocess
import sys

P0 = 1e-3     # initial pressure (model units, docs/conventions.md §1)
BULK = 1.0    # PROPS(3): K
# (step time, increment) of the two steps and the rate of each
STEPS = [(1.0, 0.1), (0.5, 0.05)]


def txc_strain_rate(step):
    r = 2e-3 if step == 0 else 4e-3
    return [[0.3 * r, 0, 0], [0, 0.3 * r, 0], [0, 0, -r]]


def shear_strain_rate(step):
    g = 4e-3 if step == 0 else 1e-3
    return [[0, g, 0], [0, 0, 0], [0, 0, 0]]  # L = grad v with v_x = gamma_dot y


def mesh(n):
    h = 1.0 / n
    nodes = {}
    k = 0
    for iz in range(n + 1):
        for iy in range(n + 1):
            for ix in range(n + 1):
                k += 1
                nodes[(ix, iy, iz)] = (k, ix * h, iy * h, iz * h)
    elems = []
    e = 0
    for iz in range(n):
        for iy in range(n):
            for ix in range(n):
                e += 1
                c = [(ix, iy, iz), (ix + 1, iy, iz), (ix + 1, iy + 1, iz), (ix, iy + 1, iz),
                     (ix, iy, iz + 1), (ix + 1, iy, iz + 1), (ix + 1, iy + 1, iz + 1),
                     (ix, iy + 1, iz + 1)]
                elems.append((e, [nodes[q][0] for q in c]))
    boundary = {key for key in nodes if any(v in (0, n) for v in key)}
    return nodes, elems, boundary


def deck(case):
    n = 1 if case == "txc" else 3
    rate = txc_strain_rate if case == "txc" else shear_strain_rate
    nodes, elems, boundary = mesh(n)
    out = ["** lode UMAT in CalculiX: %s case (tests/calculix/run_case.py)" % case,
           "*NODE, NSET=NALL"]
    out += ["%d, %.17g, %.17g, %.17g" % v for v in nodes.values()]
    out.append("*ELEMENT, TYPE=C3D8, ELSET=EALL")
    out += ["%d, %s" % (e, ", ".join(map(str, c))) for e, c in elems]
    out.append("*NSET, NSET=NBOUND")
    out += ["%d," % nodes[k][0] for k in sorted(boundary, key=lambda k: nodes[k][0])]
    out += ["*MATERIAL, NAME=@ABAQUS_LODE",
            "** PROPS: layout 1, model slot 0 ($LODE_UMAT_MODEL), bulk modulus K",
            "*USER MATERIAL, CONSTANTS=3", "1., 0., %.17g" % BULK,
            "*DEPVAR", "6",
            "*SOLID SECTION, ELSET=EALL, MATERIAL=@ABAQUS_LODE",
            "*INITIAL CONDITIONS, TYPE=STRESS"]
    for e, _ in elems:
        out += ["%d, %d, %.17g, %.17g, %.17g, 0., 0., 0." % (e, ip, -P0, -P0, -P0)
                for ip in range(1, 9)]
    strain = [[0.0] * 3 for _ in range(3)]  # total displacement gradient at the step's end
    for s, (period, inc) in enumerate(STEPS):
        grad = rate(s)
        for i in range(3):
            for j in range(3):
                strain[i][j] += grad[i][j] * period
        out += ["*STEP, INC=1000", "*STATIC, DIRECT", "%.17g, %.17g" % (inc, period),
                "*BOUNDARY"]
        for key in sorted(boundary, key=lambda k: nodes[k][0]):
            num, x, y, z = nodes[key]
            for i in range(3):
                u = strain[i][0] * x + strain[i][1] * y + strain[i][2] * z
                out.append("%d, %d, %d, %.17g" % (num, i + 1, i + 1, u))
        out += ["*NODE PRINT, NSET=NALL", "U", "*EL PRINT, ELSET=EALL", "S", "*END STEP"]
    return "\n".join(out) + "\n", nodes, boundary, rate


def drive_path(rate):
    rows = []
    for s, (period, inc) in enumerate(STEPS):
        grad = rate(s)
        rows.append([inc, round(period / inc)] + [grad[i][j] for i in range(3) for j in range(3)])
    header = ["dt", "steps"] + ["L%d%d" % (i + 1, j + 1) for i in range(3) for j in range(3)]
    return header, rows


def parse_dat(path):
    """{time: [(elem, ip, [sxx, syy, szz, sxy, sxz, syz])]} and {time: {node: (ux, uy, uz)}}."""
    stresses, disp = {}, {}
    block, time = None, None
    with open(path) as f:
        for line in f:
            m = re.match(r"\s*(stresses|displacements) \(.*\) for set \S+ and time\s+(\S+)", line)
            if m:
                block, time = m.group(1), float(m.group(2))
                (stresses if block == "stresses" else disp).setdefault(time, [] if block == "stresses" else {})
                continue
            f_ = line.split()
            if not f_ or block is None:
                continue
            try:
                nums = [float(v) for v in f_]
            except ValueError:
                block = None
                continue
            if block == "stresses" and len(nums) == 8:
                stresses[time].append((int(nums[0]), int(nums[1]), nums[2:]))
            elif block == "displacements" and len(nums) == 4:
                disp[time][int(nums[0])] = nums[1:]
    return stresses, disp


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ccx", required=True)
    ap.add_argument("--lode", required=True)
    ap.add_argument("--umat-lib", required=True)
    ap.add_argument("--model-file", dest="model", required=True)
    ap.add_argument("--case", choices=["txc", "shear"], required=True)
    ap.add_argument("--work-dir", dest="work", required=True)
    a = ap.parse_args()

    with open(a.ccx, "rb") as f:
        if b"invalid material name" not in f.read():
            print("skipped: %s was built without external user materials "
                  "(-DCALCULIX_EXTERNAL_BEHAVIOURS_SUPPORT); build one with "
                  "tools/build-ccx-with-lode.sh" % a.ccx)
            return 77
    os.makedirs(os.path.join(a.work, "lib"), exist_ok=True)
    link = os.path.join(a.work, "lib", "libLODE.so")
    if os.path.lexists(link):
        os.remove(link)
    os.symlink(os.path.abspath(a.umat_lib), link)
    text, nodes, boundary, rate = deck(a.case)
    job = os.path.join(a.work, a.case)
    with open(job + ".inp", "w") as f:
        f.write(text)
    env = dict(os.environ, LODE_UMAT_MODEL=os.path.abspath(a.model), OMP_NUM_THREADS="1",
               LD_LIBRARY_PATH=os.path.join(os.path.abspath(a.work), "lib") + ":" +
               os.environ.get("LD_LIBRARY_PATH", ""))
    run = subprocess.run([os.path.abspath(a.ccx), "-i", a.case], cwd=a.work, env=env, capture_output=True,
                         text=True, timeout=300)
    with open(job + ".ccx.log", "w") as f:
        f.write(run.stdout + run.stderr)
    if run.returncode != 0 or "ERROR" in run.stdout:
        print("ccx failed (exit %d), log %s.ccx.log:\n%s" % (run.returncode, job,
                                                               run.stdout[-3000:]))
        return 1
    stresses, disp = parse_dat(job + ".dat")

    header, rows = drive_path(rate)
    path_csv = job + "_path.csv"
    with open(path_csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    out_csv = job + "_drive.csv"
    subprocess.run([a.lode, "drive", "--model-file", a.model, "--path", path_csv, "--out", out_csv,
                    "--pressure", repr(P0), "--bulk-modulus", repr(BULK)], check=True,
                   capture_output=True)
    with open(out_csv, newline="") as f:
        drive = list(csv.DictReader(f))

    expected_increments = sum(round(p / i) for p, i in STEPS)
    errors = []
    if len(stresses) != expected_increments:
        errors.append("ccx printed %d increments, %d expected" % (len(stresses), expected_increments))
    worst = 0.0
    for row in drive:
        t = float(row["t"])
        match = [k for k in stresses if abs(k - t) < 1e-9]
        if not match:
            errors.append("no ccx output at t = %g" % t)
            continue
        ref = [float(row[c]) for c in ("T11", "T22", "T33", "T12", "T13", "T23")]
        for e, ip, s in stresses[match[0]]:
            for c in range(6):
                diff = abs(s[c] - ref[c]) / float(row["P"])
                worst = max(worst, diff)
                if diff > 2e-6:
                    errors.append("t = %g elem %d ip %d component %d: ccx %.7e, lode drive %.7e"
                                  % (t, e, ip, c, s[c], ref[c]))
    if a.case == "shear":
        t_end = max(disp)
        gamma = sum(shear_strain_rate(s)[0][1] * p for s, (p, _) in enumerate(STEPS))
        for key, (num, x, y, z) in nodes.items():
            if key in boundary:
                continue
            u = disp[t_end][num]
            if abs(u[0] - gamma * y) > 1e-9 or abs(u[1]) > 1e-9 or abs(u[2]) > 1e-9:
                errors.append("interior node %d off the affine field: %s" % (num, u))
    print("%s: %d increments, %d stress points per increment, largest |ccx - drive| / P = %.2e"
          % (a.case, len(stresses), len(next(iter(stresses.values()), [])), worst))
    for e in errors[:20]:
        print("MISMATCH", e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
