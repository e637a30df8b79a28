#!/usr/bin/python3
# %% [markdown]
# # A tour of lode from Python
#
# Cells are marked `# %%` (Jupyter, VS Code and Spyder run them one by one); the whole file
# also runs as a script: `PYTHONPATH=build/release/python /usr/bin/python3
# docs/examples/python_tour.py --out-dir /tmp/tour`. Units are lode's (grain diameter,
# grain density and contact stiffness 1), stress is tension positive, angles are radians
# unless a name ends in _deg (docs/conventions.md §1, §2). ctest runs this file (python.tour).

# %%
import argparse
import math
import os
import time

import numpy as np

import lode

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--out-dir", default="python_tour_out")
parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", ".."))
args, _ = parser.parse_known_args()
os.makedirs(args.out_dir, exist_ok=True)
print("lode", lode.version())

# %% [markdown]
# ## 1. Stress envelopes
# Five envelope shapes fitted the way the source does (MC, MN, LD from mu_TXC; WW also from
# Psi = mu_TXE/mu_TXC). mu(theta) takes NumPy arrays.

# %%
theta = np.radians([-30.0, 0.0, 30.0])
envelopes = {k: lode.Envelope.from_mu_txc(k, 0.5, 0.8) for k in ("dp", "mc", "ww", "mn", "ld")}
print("model  mu(TXC)  mu(0)   mu(TXE)")
for name, env in envelopes.items():
    print("%-5s  %.4f  %.4f  %.4f" % (name, *env.mu(theta)))

# %% [markdown]
# ## 2. The tensorial law on many points at once
# `TensorialLaw.evaluate` runs the library's batched kernels over (n, 3, 3) rate and (n,)
# pressure arrays. It reads them in place (C-contiguous float64) and returns the stress and,
# on request, the consistent tangent dT/dD (9x9, or 6x6 Mandel) as arrays, with I, mu, the
# Lode angles and the strain-rate magnitude eps_S = sqrt(J2(dev D)) (`strain_rate_magnitude`).

# %%
model = lode.load_model(os.path.join(args.root, "docs", "examples", "model_ww.json"))
law = model.law()
n = 100_000
rng = np.random.default_rng(0)
rate = np.zeros((n, 3, 3))
rate[:, 0, 1] = rate[:, 1, 0] = 10.0 ** rng.uniform(-5, -2, n)  # simple-shear-like D
pressure = np.full(n, 1e-3)
start = time.perf_counter()
out = law.evaluate(rate, pressure, mandel=True)
elapsed = time.perf_counter() - start
print("%d points in %.3f s; eps_S from %.2e to %.2e; I from %.2e to %.2e; mu from %.3f to %.3f;"
      " %d errors"
      % (n, elapsed, out["strain_rate_magnitude"].min(), out["strain_rate_magnitude"].max(),
         out["inertial_number"].min(), out["inertial_number"].max(),
         out["mu"].min(), out["mu"].max(), out["errors"]))

# %% [markdown]
# ## 3. A dataset as columns
# `read_dataset` validates the CSV with the library (as `lode fit` does), then returns a
# pandas DataFrame when pandas is installed, or a dict of NumPy arrays.

# %%
data_path = os.path.join(args.root, "data", "envelopes_smoke.csv")
everything = lode.read_dataset(data_path, as_frame=False)
mu_s = max(lode.validate_dataset(data_path).mu_s_values)  # one material: the roughest grains
keep = everything["mu_s"] == mu_s
cols = {name: values[keep] for name, values in everything.items()}
print("%d runs, %d with mu_s = %g; flows: %s" % (len(everything["mu"]), len(cols["mu"]), mu_s,
                                                 sorted(set(cols["flow"]))))
txc = cols["lode_angle_rate_deg"] == -30.0
for i_target in sorted(set(cols["inertial_number_target"][txc])):
    sel = txc & (cols["inertial_number_target"] == i_target)
    print("TXC  I = %.3g  mu = %.4f +- %.4f" % (i_target, cols["mu"][sel].mean(),
                                                cols["mu_stderr"][sel].mean()))

# %% [markdown]
# ## 4. Fit the models and keep one
# The same fit as `lode fit`; the report's ranking lists the surfaces by RMS error.

# %%
report = lode.fit(data_path, mu_s=mu_s)
print(report.brief())
best = report.ranking[0]
model_file = os.path.join(args.out_dir, "model_%s.json" % best)
with open(model_file, "w") as f:
    f.write(report.model_json(best, "docs/examples/python_tour.py"))
fitted = lode.load_model(model_file)
predicted = fitted.rheology.mu(cols["inertial_number"], np.radians(cols["lode_angle_stress_deg"]))
print("best model %s: rms |mu_model - mu| = %.4f over %d runs (written to %s)"
      % (best, np.sqrt(np.mean((predicted - cols["mu"]) ** 2)), len(predicted), model_file))

# %% [markdown]
# ## 5. One more DEM point, and what the fitted model says about it
# A very small run (120 particles, short window: seconds, noisy); `lode.dem.record` gives the
# same record `lode dem run` writes.

# %%
opts = lode.dem.options(flow="pure-shear", inertial_number=0.1, mu_s=mu_s, fidelity="smoke",
                        particles=120, equilibration_strain=0.2, window_start=0.3,
                        window_end=0.6, seed=2)
summary = lode.dem.run(opts)
record = lode.dem.record(opts, summary)
model_mu = fitted.rheology.mu(summary.inertial_number, summary.lode_angle_stress)
print("DEM pure shear: I = %.4f, theta_sigma = %.1f deg, mu = %.4f +- %.4f; model %.4f"
      % (summary.inertial_number, record["lode_angle_stress_deg"], summary.mu,
         summary.mu_stderr, model_mu))

# %% [markdown]
# ## 6. A figure (when matplotlib is installed)

# %%
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("matplotlib not installed: no figure")
if plt is not None:
    fig, ax = plt.subplots(figsize=(5, 3.5), constrained_layout=True)
    i_line = np.geomspace(cols["inertial_number"].min(), cols["inertial_number"].max(), 100)
    for theta_deg, marker, color in ((-30.0, "o", "C0"), (0.0, "s", "C2"), (30.0, "^", "C3")):
        sel = (cols["flow"] != "simple-shear") & (cols["lode_angle_rate_deg"] == theta_deg)
        if sel.any():
            ax.errorbar(cols["inertial_number"][sel], cols["mu"][sel], cols["mu_stderr"][sel],
                        fmt=marker, ms=4, capsize=2, color=color,
                        label="DEM, theta_D = %g deg" % theta_deg)
            # the model at the flow's mean measured stress Lode angle
            theta_s = math.radians(float(np.mean(cols["lode_angle_stress_deg"][sel])))
            ax.plot(i_line, fitted.rheology.mu(i_line, theta_s), "-", lw=1, color=color)
    ax.set_xscale("log")
    ax.set_xlabel("inertial number I")
    ax.set_ylabel("mu")
    ax.legend(fontsize=7)
    fig.savefig(os.path.join(args.out_dir, "mu_of_I.png"), dpi=120)
    print("figure:", os.path.join(args.out_dir, "mu_of_I.png"))
