"""Friction extraction in the scene (the wrist sensor's contact_forces = "extraction"): the wrench
(MuJoCo's force and torque sensors at the wrist site) split into the two tool tips' forces by their
estimated points and normals (friction_extraction.hpp), against MuJoCo's contact forces.

Noise free, 4.2 moving (joint 4 on its sinusoid: both tips slide): projecting the wrist force on each
tip's normal lets one tip's friction into the other's reading (0.3-0.4 N rms here); the extraction
removes it (0.02 N, measured 0.022 / 0.023 N against 0.28 / 0.36 N). The tangential forces come out within the
issue's 10 % rms of MuJoCo's while sliding (measured 7.1 / 6.9 %): the part along the line between the tips, a
pair of opposite forces that no wrench shows, is small here."""
import copy
import tomllib

import numpy as np
import pytest

from multicontact.experiment import run_scenario
from multicontact.scenario import ScenarioError, load_scenario, parse_scenario


def _run(mode, duration=2.0, noise=False):
    sc0 = load_scenario("paper_4_2_moving")
    d = tomllib.loads(open(sc0.path).read())
    for s in d["sensors"].values():
        if not noise:
            s["noise_variance"] = 0.0
            s["sliding_variance"] = 0.0
        if s["type"] == "force_torque":
            s["contact_forces"] = mode
    return run_scenario(parse_scenario(d, sc0.path), duration=duration).log


@pytest.fixture(scope="module")
def logs():
    return {m: _run(m) for m in ("projection", "extraction")}


def test_extraction_removes_the_friction_leak_between_the_tips(logs):
    names = [str(n) for n in logs["extraction"]["contact_names"]]
    err = {}
    for mode, L in logs.items():
        sel = L["t"] > 0.5
        err[mode] = np.sqrt(np.mean((L["f_measured"][sel] - L["f_true"][sel]) ** 2, axis=0))
    for tip in ("table", "board"):
        j = names.index(tip)
        assert err["extraction"][j] < 0.03
        assert err["projection"][j] > 10 * err["extraction"][j]
    j = names.index("forearm")  # its own load cell: read as before (mount spring vs contact: the plate's inertia)
    assert err["extraction"][j] < 0.01 and err["projection"][j] < 0.01


def test_tangential_forces_against_mujoco_while_sliding(logs):
    L = logs["extraction"]
    names = [str(n) for n in L["contact_names"]]
    for tip in ("table", "board"):
        j = names.index(tip)
        sl = (L["slip_speed"][:, j] > 0.005) & (L["t"] > 0.5)
        assert sl.sum() > 100
        tg, tt = L["f_tangential"][sl, j], L["f_tangential_true"][sl, j]
        rms_true = np.sqrt(np.mean(np.sum(tt ** 2, axis=1)))
        rms_err = np.sqrt(np.mean(np.sum((tg - tt) ** 2, axis=1)))
        assert rms_true > 0.2  # there is friction to extract
        assert rms_err < 0.10 * rms_true  # the goal
    assert np.isnan(L["f_tangential"][:, names.index("forearm")]).all()  # a load cell has no tangential reading
    P = logs["projection"]
    assert np.isnan(P["f_tangential"]).all()


def test_the_key_is_checked():
    sc0 = load_scenario("paper_4_2_moving")
    d = tomllib.loads(open(sc0.path).read())
    d["sensors"]["wrist"]["contact_forces"] = "split"
    with pytest.raises(ScenarioError, match="contact_forces"):
        parse_scenario(d, sc0.path)


def test_the_moment_noise_is_the_force_noise_on_a_0_1_m_lever_unless_given(monkeypatch):
    from multicontact.simulation import sensing
    sc0 = load_scenario("paper_4_2_moving")
    d = tomllib.loads(open(sc0.path).read())
    d["sensors"]["wrist"]["contact_forces"] = "extraction"
    sc = parse_scenario(d, sc0.path)
    spec = sc.sensors["wrist"]
    assert spec.torque_noise_variance is None and spec.noise_variance == pytest.approx(0.6)
    n = 200_000
    tn = sensing.extraction_moment_noise(spec, sc.seed, 0, n)
    assert tn.shape == (n, 3)
    np.testing.assert_allclose(tn.std(axis=0), np.sqrt(0.6) * 0.1, rtol=0.01)  # sqrt(0.6 N^2) on 0.1 m
    given = copy.copy(spec)
    given.torque_noise_variance = 0.02
    np.testing.assert_allclose(sensing.extraction_moment_noise(given, sc.seed, 0, n).std(axis=0), np.sqrt(0.02),
                               rtol=0.01)
    given.torque_noise_variance = 0.0
    assert sensing.extraction_moment_noise(given, sc.seed, 0, n) is None
    assert sensing.extraction_moment_noise(spec, sc.seed, 0, n, noise=False) is None
    # its own generator, (seed, 7919, sensor index): the same draws for the same seed and sensor,
    # others for another sensor
    np.testing.assert_array_equal(tn[:10], np.random.default_rng([sc.seed, 7919, 0]).normal(0.0, np.sqrt(0.6 * 0.1 ** 2), (10, 3)))
    assert not np.allclose(sensing.extraction_moment_noise(spec, sc.seed, 1, 10), tn[:10])
    # and the scene's sensing draws it for its extracting sensor, with the scenario's seed
    calls = []
    real = sensing.extraction_moment_noise

    def spy(*args, **kw):
        out = real(*args, **kw)
        calls.append((args, out))
        return out

    monkeypatch.setattr(sensing, "extraction_moment_noise", spy)
    run_scenario(sc, duration=0.02)
    assert len(calls) == 1
    (s, seed, index, steps, noise), out = calls[0]
    assert s is spec and seed == sc.seed and noise and out.shape == (steps, 3)
