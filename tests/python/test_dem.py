"""lode.dem.run: a small steady-state run through the bindings is bit-identical to `lode dem
run` with the same options, and deterministic for a seed."""
import json

import numpy as np

import lode

KNOBS = dict(flow="txc", inertial_number=0.1, mu_s=0.3, fidelity="smoke", particles=120,
             window_start=0.3, window_end=0.6, equilibration_strain=0.2, seed=4)


def test_run_matches_the_command_line(lode_cli, tmp_path):
    opts = lode.dem.options(**KNOBS)
    assert opts.fidelity.name == "smoke+overrides" and opts.theta_deg == -30.0
    calls = []
    summary = lode.dem.run(opts, progress=lambda strain, mu, p: calls.append(strain))
    rec = lode.dem.record(opts, summary)
    assert summary.mu > 0 and summary.pressure > 0
    assert np.allclose(summary.stress, summary.stress.T)
    out = tmp_path / "run.json"
    lode_cli("dem", "run", "--flow", "txc", "--inertial-number", "0.1", "--mu-s", "0.3",
             "--fidelity", "smoke", "--particles", "120", "--window-start", "0.3",
             "--window-end", "0.6", "--equilibration-strain", "0.2", "--seed", "4", "--quiet",
             "--out", str(out))
    cli = json.loads(out.read_text())
    for key in ("mu", "pressure", "stress", "inertial_number", "steps", "volume_fraction"):
        assert rec[key] == cli[key], key
    again = lode.dem.run(**KNOBS)
    assert again.mu == summary.mu and np.array_equal(again.stress, summary.stress)


def test_bad_options_are_refused():
    import pytest
    with pytest.raises(ValueError):
        lode.dem.options(inertial_number=-1.0)
    with pytest.raises(TypeError):
        lode.dem.options(no_such_knob=3)


def test_targeted_knobs_reach_the_run_as_on_the_command_line(lode_cli, tmp_path):
    knobs = dict(KNOBS, target_error_mu=0.05, max_strain=1.5, detect_start=False)
    opts = lode.dem.options(**knobs)
    assert opts.fidelity.detect_start is False and opts.fidelity.max_strain == 1.5
    rec = lode.dem.record(opts, lode.dem.run(opts))
    assert rec["averaging"] == "floor-window"
    assert rec["fidelity_knobs"]["detect_start"] is False
    out = tmp_path / "targeted.json"
    lode_cli("dem", "run", "--flow", "txc", "--inertial-number", "0.1", "--mu-s", "0.3",
             "--fidelity", "smoke", "--particles", "120", "--window-start", "0.3",
             "--window-end", "0.6", "--equilibration-strain", "0.2", "--seed", "4",
             "--target-error-mu", "0.05", "--max-strain", "1.5", "--detect-start", "false",
             "--quiet", "--out", str(out))
    cli = json.loads(out.read_text())
    for key in ("mu", "mu_stderr", "strain_window", "stop_reason", "steps"):
        assert rec[key] == cli[key], key
