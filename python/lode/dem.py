"""lode.dem: one steady-state DEM run (the engine behind `lode dem run`, docs/dem_engine.md).

    opts = lode.dem.options(flow="txc", inertial_number=0.1, mu_s=0.3, fidelity="smoke",
                            particles=200, seed=1)
    summary = lode.dem.run(opts)
    record = lode.dem.record(opts, summary)   # the run record as a dict
"""

import json as _json

from . import _lode

_dem = _lode.dem
Fidelity = _dem.Fidelity
RunOptions = _dem.RunOptions
RunSummary = _dem.RunSummary
fidelity_presets = _dem.fidelity_presets

_FIDELITY_KNOBS = ("particles", "target_pressure", "timestep", "equilibration_strain",
                   "equilibration_time", "window_start", "window_end", "blocks",
                   "sample_interval", "target_error_mu", "target_error_theta_deg", "max_strain",
                   "detect_start")


def options(flow="simple-shear", inertial_number=0.1, mu_s=0.1, fidelity="smoke", **knobs):
    """RunOptions from keywords: flow, inertial_number, mu_s, a fidelity preset name, any
    fidelity knob (particles, timestep, window_end, ...) and any RunOptions field (seed,
    theta_deg, threads, ...). Overridden knobs rename the fidelity to "<preset>+overrides",
    as `lode dem run` does."""
    o = RunOptions()
    o.flow = flow
    o.inertial_number = inertial_number
    o.mu_s = mu_s
    f = Fidelity(fidelity)
    overridden = False
    for key in list(knobs):
        if key in _FIDELITY_KNOBS:
            setattr(f, key, knobs.pop(key))
            overridden = True
    if overridden:
        f.name = fidelity + "+overrides"
    o.fidelity = f
    for key, value in knobs.items():
        if not hasattr(o, key):
            raise TypeError("unknown run option '%s'" % key)
        setattr(o, key, value)
    ok, error = o.is_valid()
    if not ok:
        raise ValueError(error)
    return o


def run(opts=None, progress=None, **kwargs):
    """Run one steady-state point. opts: RunOptions (or keywords for options()). progress:
    optional callable(strain, mu, P), called every opts.progress_interval wall seconds.
    Returns a RunSummary (stress tension positive, angles in radians)."""
    if opts is None:
        opts = options(**kwargs)
    elif kwargs:
        raise TypeError("pass either RunOptions or keywords, not both")
    return _dem.run(opts, progress)


def record(opts, summary, command="python: lode.dem.run"):
    """The run record (the JSON `lode dem run --out` writes) as a dict."""
    return _json.loads(_dem.record_json(opts, summary, command))
