"""lode module: envelopes, rate law, tensorial law (batched over NumPy arrays in place) and model
files, checked against the single-point law, finite differences and closed forms."""
import json
import math
import os
import warnings

import numpy as np
import pytest

import lode


def test_envelopes_closed_forms():
    mc = lode.Envelope.mohr_coulomb(0.5)
    # MC: mu_TXC = 2 sqrt3 s / (3 - s), mu_TXE = 2 sqrt3 s / (3 + s).
    assert mc.mu(-math.pi / 6) == pytest.approx(2 * math.sqrt(3) * 0.5 / 2.5, rel=1e-14)
    assert mc.mu(math.pi / 6) == pytest.approx(2 * math.sqrt(3) * 0.5 / 3.5, rel=1e-14)
    ww = lode.Envelope.willam_warnke(0.6, 0.8)
    assert ww.mu_txc == pytest.approx(0.6) and ww.psi == pytest.approx(0.8)
    assert ww.mu(math.pi / 6) == pytest.approx(0.48, rel=1e-12)
    dp = lode.Envelope.from_mu_txc("dp", 0.4)
    theta = np.linspace(-math.pi / 6, math.pi / 6, 7)
    values = dp.mu(theta)
    assert values.shape == (7,) and np.all(values == 0.4)
    for kind in ("mc", "mn", "ld"):
        e = lode.Envelope.from_mu_txc(kind, 0.5)
        assert e.kind == kind and e.mu(-math.pi / 6) == pytest.approx(0.5, rel=1e-12)
        assert e.mu(math.pi / 6) < 0.5
    with pytest.raises(ValueError):
        lode.Envelope.willam_warnke(0.5, 0.3)
    with pytest.raises(ValueError):
        lode.Envelope.from_mu_txc("xx", 0.5)


def test_rate_law():
    p = lode.PowerLaw(0.3, 0.5, 0.8)
    assert p.mu(0.1) == pytest.approx(0.3 + 0.5 * 0.1**0.8, rel=1e-14)
    assert p.inertial_number(p.mu(0.05)) == pytest.approx(0.05, rel=1e-12)
    r = lode.RheologyModel.separable("mn", p)
    assert r.mu(0.1, -math.pi / 6) == pytest.approx(p.mu(0.1), rel=1e-12)
    i = r.inertial_number(r.mu(0.02, 0.1), 0.1)
    assert i == pytest.approx(0.02, rel=1e-8)


def _law():
    return lode.TensorialLaw(lode.RheologyModel.separable("mc", lode.PowerLaw(0.3, 0.4, 0.9)))


def _random_states(n, seed=3):
    rng = np.random.default_rng(seed)
    rate = rng.normal(size=(n, 3, 3)) * 1e-3
    pressure = rng.uniform(1e-4, 1e-2, size=n)
    return rate, pressure


def test_batch_matches_single_point_bit_for_bit():
    law = _law()
    rate, pressure = _random_states(70)
    out = law.evaluate(rate, pressure, tangent=True, mandel=True, dstress_dpressure=True)
    assert out["stress"].shape == (70, 3, 3) and out["tangent"].shape == (70, 9, 9)
    assert out["tangent_mandel"].shape == (70, 6, 6) and out["errors"] == 0
    for p in range(70):
        one = law.evaluate_point(rate[p], pressure[p])
        assert np.array_equal(out["stress"][p], one["stress"])
        assert np.array_equal(out["tangent"][p], one["tangent"])
        assert np.array_equal(out["dstress_dpressure"][p], one["dstress_dpressure"])
        assert out["mu"][p] == one["mu"] and out["inertial_number"][p] == one["inertial_number"]
    # (n, 9) input is the same memory layout.
    flat = law.evaluate(rate.reshape(70, 9), pressure)
    assert np.array_equal(flat["stress"], out["stress"])


def test_stress_obeys_the_law():
    law = _law()
    rate, pressure = _random_states(16)
    out = law.evaluate(rate, pressure)
    for p in range(16):
        t = out["stress"][p]
        assert -np.trace(t) / 3 == pytest.approx(pressure[p], rel=1e-12)
        s = t + pressure[p] * np.eye(3)
        mu = math.sqrt(0.5 * np.sum(s * s)) / pressure[p]
        assert mu == pytest.approx(out["mu"][p], rel=1e-6)
        assert out["mu"][p] == pytest.approx(
            law.rheology.mu(out["inertial_number"][p], out["lode_angle_stress"][p]), rel=1e-12)


def test_tangent_against_finite_differences():
    law = _law()
    rate, pressure = _random_states(1, seed=11)
    d0 = 0.5 * (rate[0] + rate[0].T)
    out = law.evaluate(rate, pressure, tangent=True)
    c = out["tangent"][0]
    h = 1e-9
    for k in range(3):
        for l in range(3):
            e = np.zeros((3, 3))
            e[k, l] = h
            plus = law.evaluate_point(d0 + e, pressure[0])["stress"]
            minus = law.evaluate_point(d0 - e, pressure[0])["stress"]
            fd = (plus - minus) / (2 * h)
            np.testing.assert_allclose(c[:, 3 * k + l].reshape(3, 3), fd, rtol=1e-5,
                                       atol=1e-6 * np.abs(c).max())


def test_inputs_are_read_in_place_and_outputs_written_in_place():
    law = _law()
    rate, pressure = _random_states(40)
    # A C-contiguous view into a larger buffer is accepted as it is (no copy needed).
    big = np.zeros((50, 3, 3))
    big[5:45] = rate
    view = big[5:45]
    assert view.base is big
    ref = law.evaluate(rate, pressure)
    # Outputs: preallocated views into larger buffers are written in place and returned.
    stress_buf = np.full((42, 3, 3), -7.0)
    mu_buf = np.full(41, -7.0)
    out = {"stress": stress_buf[1:41], "mu": mu_buf[:40]}
    res = law.evaluate(view, pressure, out=out)
    assert res["stress"] is out["stress"] and res["mu"] is out["mu"]
    assert np.shares_memory(res["stress"], stress_buf)
    assert np.array_equal(stress_buf[1:41], ref["stress"])
    assert np.all(stress_buf[0] == -7.0) and np.all(stress_buf[41] == -7.0)
    assert np.array_equal(mu_buf[:40], ref["mu"]) and mu_buf[40] == -7.0
    # Arrays made by the call are NumPy-owned buffers the library wrote (not copies of one).
    assert ref["stress"].flags["OWNDATA"] and ref["stress"].base is None
    # Anything that would need a copy is refused with a message saying how to convert.
    with pytest.raises(TypeError, match="ascontiguousarray"):
        law.evaluate(np.asfortranarray(rate), pressure)
    with pytest.raises(TypeError, match="float64"):
        law.evaluate(rate.astype(np.float32), pressure)
    with pytest.raises(TypeError):
        law.evaluate(big[::2][:25], pressure[:25])  # strided view
    with pytest.raises(ValueError):
        law.evaluate(rate, pressure[:-1])
    with pytest.raises(ValueError):
        law.evaluate(rate, pressure, out={"stress": np.zeros((39, 3, 3))})


def test_strain_rate_magnitude_and_its_deprecated_alias():
    # eps_S = sqrt(J2(dev sym D)) under the name of `lode eval` JSON (docs/cli.md); shear_rate,
    # which in run records means gamma-dot of simple shear, stays one release as an alias.
    law = _law()
    rate, pressure = _random_states(12, seed=5)
    out = law.evaluate(rate, pressure)
    d = 0.5 * (rate + np.transpose(rate, (0, 2, 1)))
    dev = d - np.trace(d, axis1=1, axis2=2)[:, None, None] * np.eye(3) / 3
    eps_s = np.sqrt(0.5 * np.sum(dev * dev, axis=(1, 2)))
    np.testing.assert_allclose(out["strain_rate_magnitude"], eps_s, rtol=1e-12)
    assert out["shear_rate"] is out["strain_rate_magnitude"]
    one = law.evaluate_point(rate[3], pressure[3])
    assert one["strain_rate_magnitude"] == out["strain_rate_magnitude"][3]
    assert one["shear_rate"] == one["strain_rate_magnitude"]
    # out= under the new key is silent; under the old key it still works, with a warning.
    buf = np.zeros(12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = law.evaluate(rate, pressure, out={"strain_rate_magnitude": buf})
    assert np.shares_memory(res["strain_rate_magnitude"], buf)
    assert np.array_equal(buf, out["strain_rate_magnitude"])
    old = np.zeros(12)
    with pytest.warns(DeprecationWarning, match="strain_rate_magnitude"):
        res = law.evaluate(rate, pressure, out={"shear_rate": old})
    assert np.shares_memory(res["strain_rate_magnitude"], old)
    assert np.array_equal(old, out["strain_rate_magnitude"])


def test_error_points_are_flagged():
    law = _law()
    rate, pressure = _random_states(4)
    pressure[2] = -1.0
    res = law.evaluate(rate, pressure)
    assert res["errors"] == 1
    assert list(res["status"] < 0) == [False, False, True, False]
    assert np.all(res["stress"][2] == 0.0)


def test_model_files(source_dir, tmp_path):
    model = lode.load_model(os.path.join(source_dir, "tests", "capi", "model_ww.json"))
    assert model.rheology.envelope_kind == "ww"
    law = model.law()
    again = lode.parse_model(model.to_json())
    rate, pressure = _random_states(8)
    np.testing.assert_array_equal(law.evaluate(rate, pressure)["stress"],
                                  again.law().evaluate(rate, pressure)["stress"])
    text = json.loads(model.to_json())
    text["rate_law"]["mu_txc"]["alpha"] = -1.0
    with pytest.raises(lode.ModelFileError, match="rate_law.mu_txc.alpha"):
        lode.parse_model(json.dumps(text))
    with pytest.raises(lode.ModelFileError):
        lode.load_model(str(tmp_path / "missing.json"))
