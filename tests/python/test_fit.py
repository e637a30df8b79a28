"""lode.fit gives the same model as `lode fit` for the same data and options."""
import json
import math
import os

import numpy as np
import pytest

import lode


def test_fit_matches_the_command_line(source_dir, lode_cli, tmp_path):
    data = os.path.join(source_dir, "data", "envelopes_smoke.csv")
    mu_s = lode.validate_dataset(data).mu_s_values[0]
    report = lode.fit(data, models=["ww", "mn"], mu_s=mu_s)
    assert set(report.ranking) == {"ww", "mn"}
    assert "ww" in report.brief()
    assert json.loads(report.to_json())
    out = tmp_path / "model.json"
    # --allow-warnings: the shipped WW fit has diagnostic warnings, which otherwise keep it out
    # of the model file (docs/calibration.md "Fit diagnostics")
    lode_cli("fit", "--data", data, "--models", "ww", "--mu-s", repr(mu_s), "--out", str(out),
             "--allow-warnings")
    cli = json.loads(out.read_text())
    mine = json.loads(report.model_json("ww"))
    assert mine["rate_law"] == cli["rate_law"]
    params = report.surface_parameters("ww")
    assert params["alpha"][0] == cli["rate_law"]["mu_txc"]["alpha"]
    model = report.model("ww")
    assert model.rheology.envelope_kind == "ww"


def test_diagnostics_well_posedness_and_uncertainty_match_the_command_line(
        source_dir, lode_cli, tmp_path):
    data = os.path.join(source_dir, "data", "envelopes_smoke.csv")
    mu_s = lode.validate_dataset(data).mu_s_values[0]
    report = lode.fit(data, models=["ww"], mu_s=mu_s)
    out, js = tmp_path / "model.json", tmp_path / "report.json"
    lode_cli("fit", "--data", data, "--models", "ww", "--mu-s", repr(mu_s), "--out", str(out),
             "--json", str(js), "--allow-warnings")
    cli = json.loads(js.read_text())
    (ww,) = [s for s in cli["surfaces"] if s["model"] == "ww"]
    assert report.surface_warnings("ww") == [
        (w["kind"], w["message"]) for w in ww["estimate"]["warnings"]]
    assert report.surface_well_posed("ww") == [tuple(r) for r in ww["well_posed_inertial_ranges"]]
    assert report.surface_rate_law("ww") == ww["rate_law"] == "power"

    text = json.loads(out.read_text())
    assert text["schema_version"] == 3
    model = lode.load_model(str(out))
    cov = model.covariance
    assert cov["parameters"] == text["parameter_covariance"]["parameters"]
    np.testing.assert_array_equal(cov["matrix"], np.array(text["parameter_covariance"]["matrix"]))

    # the 1-sigma of mu at the point `lode eval --uncertainty` evaluates
    ev = json.loads(lode_cli("eval", "--model-file", str(out), "--strain-rate", "0,0,0,0.01,0,0",
                             "--pressure", "1e-3", "--uncertainty").stdout)
    mu, sd = model.uncertainty(ev["inertial_number"], ev["lode_angle_stress"])
    assert mu == pytest.approx(ev["mu_rate_law"], rel=1e-14)
    assert sd == pytest.approx(ev["mu_stddev"], rel=1e-14)
    assert sd > 0

    # each well-posed range of the surface (TXC, pure shear and TXE all well-posed) lies in a
    # well-posed range of its TXC section
    txc = model.rheology.well_posed_ranges(-math.pi / 6)
    assert report.surface_well_posed("ww")
    for lo, hi in report.surface_well_posed("ww"):
        assert lo < hi
        assert any(a <= lo * (1 + 1e-9) and b >= hi * (1 - 1e-9) for a, b in txc)


def test_well_posedness_of_the_jop_law_with_gdr_midi_glass_beads():
    # mu_1 = tan 21 deg, mu_2 = tan 33 deg, I_0 = 0.279: well-posed for I in about
    # [0.0194, 0.840] (the edges solved independently by bisection on the discriminant)
    jop = lode.JopLaw(math.tan(math.radians(21)), math.tan(math.radians(33)), 0.279)
    model = lode.RheologyModel.separable_jop("dp", jop)
    assert model.rate_law == "jop"
    (rng,) = model.well_posed_ranges(0.0, 1e-4, 10.0)
    assert rng[0] == pytest.approx(0.0194017, rel=1e-5)
    assert rng[1] == pytest.approx(0.840272, rel=1e-5)
    mu = float(jop.mu(0.1))
    c = 0.1 * (jop.mu_2 - jop.mu_1) * jop.I_0 / (0.1 + jop.I_0) ** 2 / mu
    assert lode.barker_discriminant(mu, c * mu) == pytest.approx(
        4 * c * c - 4 * c + mu * mu * (1 - c / 2) ** 2, rel=1e-14)
    assert lode.barker_discriminant(mu, c * mu) < 0


def test_model_without_covariance_has_no_uncertainty(source_dir):
    model = lode.load_model(os.path.join(source_dir, "tests", "capi", "model_ww.json"))
    assert model.covariance is None
    with pytest.raises(ValueError):
        model.uncertainty(0.01, 0.0)
