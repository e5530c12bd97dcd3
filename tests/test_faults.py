"""Faults in scenario files ([[faults]], simulation/faults.py, cpp/simulation/faults.hpp): every key
parsed and bad values rejected naming the file and the key; every fault applied where the real one
happens, checked in the log and in MuJoCo's state:

* readings: inside the window NaN / the previous reading / 0 / + bias / the spike value / noise of
  the given std, and outside it the clean reading to the last bit (the same run without the fault
  is identical up to the window);
* a surface: the mount's anchor follows the commanded profile (the plate's MuJoCo position, out
  of contact, within its spring-mass lag m d''/k), a load cell under it reads the contact force,
  not k x; a start gap leaves the contact open from t = 0 while the controller's estimate is the
  nominal one;
* the plant's torque never exceeds a torque limit and is the delayed command elsewhere;
* encoders: q, q_dot the controller sees are quantised / noisy inside the window only;
* jitter: the servo instants move by whole physics steps within the bound, the grid is kept.
"""
import copy
import math
import tomllib

import numpy as np
import pytest

from multicontact.experiment import Experiment, SimulationDiverged
from multicontact.scenario import SCENARIO_DIR, ScenarioError, load_scenario, parse_scenario

BASE = tomllib.loads((SCENARIO_DIR / "paper_4_2_static.toml").read_text())
H = 0.002
TABLE, BOARD, FOREARM = 1, 2, 0  # contact columns of 4.2 static


def _data(faults, duration=1.0, noise=None):
    d = copy.deepcopy(BASE)
    d["duration"] = duration
    d["faults"] = faults
    if noise is not None:
        for s in d["sensors"].values():
            s["noise_variance"] = noise
    return d


def _sc(faults, **kw):
    return parse_scenario(_data(faults, **kw), "faults.toml")


def _run(sc):
    """The log, also of a run that diverged (up to the divergence)."""
    try:
        return Experiment(sc).run().log
    except SimulationDiverged as e:
        return e.log


# ---------------------------------------------------------------------------- parsing
@pytest.mark.parametrize("fault, key, msg", [
    ({"kind": "smoke"}, "faults[0].kind", "unknown value 'smoke'"),
    ({"kind": "bias", "value": 1.0, "target": "nose"}, "faults[0].target", "unknown sensor 'nose'"),
    ({"kind": "bias", "value": 1.0, "target": ["wrist"]}, "faults[0].target", "one sensor name"),
    ({"kind": "bias"}, "faults[0].value", "needs 'value'"),
    ({"kind": "dropout", "value": 1.0}, "faults[0].value", "not a parameter of a 'dropout' fault"),
    ({"kind": "dropout", "duration": 1.0, "t_end": 2.0}, "faults[0].t_end", "duration or t_end, not both"),
    ({"kind": "dropout", "t_start": 1.0, "t_end": 0.5}, "faults[0].t_end", "must be after t_start"),
    ({"kind": "dropout", "t_start": -1.0}, "faults[0].t_start", "must be >= 0"),
    ({"kind": "dropout", "duration": 0.0}, "faults[0].duration", "must be > 0"),  # a window without a cycle
    ({"kind": "encoder_noise", "std": 0.001, "velocity_std": -1.0}, "faults[0].velocity_std", "must be >= 0"),
    ({"kind": "encoder_quantization", "resolution": 0.001, "velocity_resolution": -0.1},
     "faults[0].velocity_resolution", "must be >= 0"),
    ({"kind": "encoder_quantization", "resolution": 0.0}, "faults[0].resolution", "must be > 0"),
    ({"kind": "start_gap", "target": "table", "distance": "far"}, "faults[0].distance", "must be a number"),
    ({"kind": "start_gap", "target": "table"}, "faults[0].distance", "needs 'distance'"),
    ({"kind": "noise_burst", "std": -1.0}, "faults[0].std", "must be >= 0"),
    ({"kind": "noise_burst", "std": "big"}, "faults[0].std", "must be a number"),
    ({"kind": "surface_motion", "target": "wrist", "amplitude": 0.01}, "faults[0].target", "needs an object"),
    ({"kind": "surface_motion", "target": "table"}, "faults[0].amplitude", "needs 'amplitude'"),
    ({"kind": "surface_motion", "target": "table", "amplitude": 0.01, "duration": 0.05, "ramp": 0.05},
     "faults[0].ramp", "longer than the window"),
    ({"kind": "surface_motion", "target": "table", "amplitude": 0.01, "profile": "jerk"}, "faults[0].profile",
     "unknown value 'jerk'"),
    ({"kind": "start_gap", "target": "table", "distance": 0.01, "t_start": 1.0}, "faults[0].t_start",
     "not for a start_gap"),
    ({"kind": "torque_limit", "limit": [0.0]}, "faults[0].limit", "values > 0"),
    ({"kind": "torque_limit", "target": ["joint1", "joint2"], "limit": [1.0, 2.0, 3.0]}, "faults[0].limit",
     "one value per target joint"),
    ({"kind": "torque_limit", "target": ["all", "joint1"], "limit": [1.0]}, "faults[0].target", "not both"),
    ({"kind": "encoder_quantization", "bits": 12, "resolution": 0.001}, "faults[0].resolution",
     "resolution \\[rad\\] or bits"),
    ({"kind": "encoder_quantization", "bits": 0}, "faults[0].bits", "must be > 0"),
    ({"kind": "jitter", "amplitude": 0.0001}, "faults[0].amplitude", "below one physics step"),
    ({"kind": "jitter", "amplitude": 0.001}, "faults[0].amplitude", "without a physics step"),
    ({"kind": "jitter", "amplitude": 0.0005, "target": "all"}, "faults[0].target", "not for jitter"),
])
def test_bad_fault_keys_name_the_file_and_key(fault, key, msg):
    with pytest.raises(ScenarioError, match=msg) as e:
        _sc([fault])
    assert e.value.key == key and e.value.file == "faults.toml"


def test_bad_fault_in_a_file_names_it(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text((SCENARIO_DIR / "paper_4_2_static.toml").read_text() +
                 '\n[[faults]]\nkind = "bias"\ntarget = "wrist"\n')
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(e.value).startswith(f"{p}: [faults[0].value]") and "needs 'value'" in str(e.value)


def test_surface_motion_on_a_fixed_object_is_refused():
    d = _data([{"kind": "surface_motion", "target": "table", "amplitude": 0.01}])
    t = d["objects"]["table"]
    for k in ("stiffness", "tangential_stiffness", "mass"):
        del t[k]
    t["mount"] = "fixed"
    with pytest.raises(ScenarioError, match="is fixed: a surface moves through a spring mount") as e:
        parse_scenario(d, "f.toml")
    assert e.value.key == "faults[0].target"


def test_unknown_joint_is_refused_when_the_scene_is_built():
    sc = _sc([{"kind": "encoder_noise", "target": ["joint1", "elbow"], "std": 0.001}])
    with pytest.raises(ScenarioError, match="unknown joint 'elbow'") as e:
        Experiment(sc)
    assert e.value.key == "faults[0].target"


def test_fault_defaults_and_windows():
    sc = _sc([{"kind": "spike", "value": 1000.0, "t_start": 0.05},
              {"kind": "bias", "value": 1.0, "t_start": 0.5},
              {"kind": "encoder_quantization", "bits": 16, "t_start": 0.2, "t_end": 0.3},
              {"kind": "surface_motion", "target": "table", "amplitude": 0.005, "t_start": 0.1, "duration": 0.3},
              {"kind": "start_gap", "target": "board", "distance": 0.01}])
    f = sc.faults
    assert f[0].target == "all" and f[0].t_end == pytest.approx(0.052)  # a spike: one servo cycle
    assert f[1].t_end == math.inf
    assert f[2].resolution == pytest.approx(2 * math.pi / 65536)
    assert (f[3].profile, f[3].ramp, f[3].t_end) == ("smooth", 0.05, pytest.approx(0.4))
    ex = Experiment(sc, duration=0.6)
    assert ex.faults.windows == [(25, 26), (250, 300), (100, 150), (50, 200), (0, 0)]
    assert ex.faults.names == ["spike:all", "bias:all", "encoder_quantization:all", "surface_motion:table",
                               "start_gap:board"]


# ---------------------------------------------------------------------------- readings
READINGS = [  # fault, the contacts it targets, the check inside the window (fm, clean, k0)
    ({"kind": "dropout", "target": "wrist", "t_start": 0.3, "duration": 0.04}, [TABLE, BOARD],
     lambda fm, fc, k0: np.isnan(fm).all()),
    ({"kind": "frozen", "target": "all", "t_start": 0.3, "duration": 0.04}, [FOREARM, TABLE, BOARD],
     lambda fm, fc, k0: (fm == fm[:1]).all() and (fc != fc[:1]).any()),
    ({"kind": "zero", "target": "forearm_load_cell", "t_start": 0.3, "duration": 0.04}, [FOREARM],
     lambda fm, fc, k0: (fm == 0.0).all()),
    ({"kind": "bias", "target": "wrist", "value": 3.0, "t_start": 0.3, "duration": 0.04}, [TABLE, BOARD],
     lambda fm, fc, k0: np.allclose(fm - fc, 3.0, rtol=0, atol=1e-12)),
    ({"kind": "spike", "target": "all", "value": 1000.0, "t_start": 0.3}, [FOREARM, TABLE, BOARD],
     lambda fm, fc, k0: fm.shape[0] == 1 and (fm == 1000.0).all()),
    ({"kind": "noise_burst", "target": "wrist", "std": 2.0, "t_start": 0.3, "duration": 0.4}, [TABLE, BOARD],
     lambda fm, fc, k0: abs(np.std(fm - fc) - 2.0) < 0.2 and abs(np.mean(fm - fc)) < 0.3),
]


@pytest.mark.parametrize("fault, targets, inside", READINGS, ids=[r[0]["kind"] for r in READINGS])
def test_reading_faults_inside_the_window_only(fault, targets, inside):
    clean = _run(_sc([], duration=0.8))
    L = _run(_sc([fault], duration=0.8))
    k0 = 150
    k1 = k0 + (1 if fault["kind"] == "spike" else round(fault["duration"] / H))
    assert np.array_equal(L["fault_active"][:, 0], (np.arange(len(L["t"])) >= k0) & (np.arange(len(L["t"])) < k1))
    fm, fc = L["f_measured"], L["f_measured_clean"]
    # up to the window the run is the fault-free one, bit for bit; the clean reading is the reading
    assert np.array_equal(fm[:k0], clean["f_measured"][:k0]) and np.array_equal(L["tau"][:k0], clean["tau"][:k0])
    assert np.array_equal(fc[:k0], fm[:k0])
    if fault["kind"] == "frozen":  # held at the last reading before the window
        assert (fm[k0:k1] == fm[k0 - 1]).all()
        assert inside(fm[k0 - 1:k1][:, targets], fc[k0:k1][:, targets], k0)
    else:
        assert inside(fm[k0:k1][:, targets], fc[k0:k1][:, targets], k0)
    others = [j for j in range(3) if j not in targets]
    assert np.array_equal(fm[:, others], fc[:, others], equal_nan=True)  # the other sensor's contacts: clean
    n = min(len(L["t"]), len(fm))
    assert np.array_equal(fm[k1:n], fc[k1:n])  # after the window: clean again (whatever the physics does)
    assert np.isfinite(fc).all()


# ---------------------------------------------------------------------------- surfaces
def _plate_scenario(fault):
    d = _data([fault], duration=1.0)
    d["objects"]["plate"] = {"type": "box", "half_sizes": [0.05, 0.05, 0.01], "pos": [1.5, 1.5, 0.0],
                             "normal": [0.0, 0.0, -1.0], "mount": "spring", "stiffness": 6000.0, "mass": 0.01}
    return parse_scenario(d, "plate.toml")


def _profile(t, kind, t0, t1, A, ramp):
    """The commanded anchor offset (the fault's definition, written out here)."""
    d = np.zeros_like(t)
    on = (t >= t0) & (t < t1)
    if kind == "step":
        d[on] = A
        return d
    s = np.clip(np.minimum((t - t0) / ramp, (t1 - t) / ramp), 0.0, 1.0)
    s = s if kind == "ramp" else 0.5 * (1 - np.cos(np.pi * s))
    return np.where(on, A * s, 0.0)


@pytest.mark.parametrize("profile, tol", [("smooth", 3e-5), ("ramp", 3e-4), ("step", None)])
def test_surface_motion_moves_the_mount_anchor(profile, tol):
    A, t0, t1, ramp = 0.01, 0.2, 0.7, 0.1
    sc = _plate_scenario({"kind": "surface_motion", "target": "plate", "amplitude": A, "t_start": t0,
                          "t_end": t1, "profile": profile, "ramp": ramp})
    ex = Experiment(sc)
    loop, L = ex.closed_loop()
    qa = ex.scene.objects["plate"].joints[0][0]
    ts, xs, zs = [], [], []
    body = ex.scene.body_id("plate")
    for k in range(ex.n_steps):
        assert loop.run(k, k + 1) == (k + 1, 0)
        ts.append(ex.plant.data.time)
        xs.append(ex.plant.data.qpos[qa])
        zs.append(ex.plant.data.xpos[body][2])
    t, x = np.array(ts), np.array(xs)
    d = _profile(t, profile, t0, t1, A, ramp)
    assert np.allclose(np.array(zs) - zs[0], -(x - x[0]), atol=1e-12)  # the slide is along -z: away = down
    assert abs(x[t < t0]).max() < 1e-9
    if tol is not None:
        assert abs(x - d).max() < tol, abs(x - d).max()
    else:  # a step: the plate's 775 rad/s mount settles within 30 ms
        settled = ((t > t0 + 0.03) & (t < t1)) | (t > t1 + 0.03)
        assert abs(x - d)[settled].max() < 1e-6 and x[(t > t0 + 0.03) & (t < t1)].min() > 0.99 * A


def test_a_load_cell_moves_with_its_mount():
    """The forearm object's anchor retracts 2 mm (in contact): the load cell still reads the contact
    force (to the plate's inertia), where k x would be 12 N off."""
    sc = _sc([{"kind": "surface_motion", "target": "forearm_object", "amplitude": 0.002, "t_start": 0.3,
               "duration": 0.4, "ramp": 0.1}], duration=1.0, noise=0.0)
    L = _run(sc)
    w = (L["t"] >= 0.3) & (L["t"] < 0.7)
    err = np.abs(L["f_measured"][:, FOREARM] - L["f_true"][:, FOREARM])
    assert L["ncontacts"][w, FOREARM].min() > 0 and err[w].max() < 0.5, err[w].max()
    assert np.isfinite(L["tau"]).all() and len(L["t"]) == 500


def test_start_gap_opens_the_contact_at_t0():
    L0 = _run(_sc([], duration=0.1))
    ex = Experiment(_sc([{"kind": "start_gap", "target": "table", "distance": 0.02}], duration=0.1))
    L = ex.run().log
    n = ex.scene.objects["table"].normal
    # the surfaces just touch at q0 (MuJoCo's contacts appear from cycle 2, a few cycles open while the
    # forces build up); the table, 20 mm away, stays untouched over the first 0.1 s, the others are made
    assert (L0["ncontacts"][:, TABLE] > 0).mean() > 0.5 and L0["f_true"][:, TABLE].max() > 1.0
    assert (L["ncontacts"][:, TABLE] == 0).all() and (L["f_true"][:, TABLE] == 0.0).all()
    assert (L["ncontacts"][:, [FOREARM, BOARD]] > 0).mean(axis=0).min() > 0.3
    assert np.allclose(L["surface_pos"][0, TABLE] - ex.scene.objects["table"].point, 0.02 * n, atol=1e-12)
    # the controller's estimate is the nominal one
    assert np.array_equal(L["contact_point"][0], L0["contact_point"][0])
    assert np.array_equal(L0["surface_pos"][0, TABLE], ex.scene.objects["table"].point)


# ---------------------------------------------------------------------------- plant and servo loop
def test_torque_limit_clips_the_plant_torque():
    lim = np.array([40.0, 40.0, 10.0, 2.0, 2.0, 2.0])
    L = _run(_sc([{"kind": "torque_limit", "limit": lim.tolist(), "t_start": 0.2, "duration": 0.4}], duration=0.8))
    tau, ap = L["tau"], L["tau_applied"]
    n = len(ap)
    prev = np.vstack([ap[:1], tau[:n - 1]])  # one period of delay: the plant applies the last cycle's tau
    w = (L["t"][:n] >= 0.2 - 1e-9) & (L["t"][:n] < 0.6 - 1e-9)
    assert np.array_equal(ap[~w][1:], prev[~w][1:])
    assert np.array_equal(ap[w], np.clip(prev[w], -lim, lim))
    assert (np.abs(ap[w]) <= lim).all() and (np.abs(prev[w]) > lim).any()  # it did clip


def test_encoder_faults_on_the_controller_input():
    res, vres = 2 * np.pi / 2 ** 12, 0.01
    L = _run(_sc([{"kind": "encoder_quantization", "bits": 12, "velocity_resolution": vres, "t_start": 0.2,
                   "duration": 0.2},
                  {"kind": "encoder_noise", "target": ["joint1", "joint2"], "std": 1e-3, "velocity_std": 0.01,
                   "t_start": 0.5, "duration": 0.4}], duration=1.0))
    k = np.arange(len(L["t"]))
    q, qi, qd, qdi = L["q"], L["q_input"], L["qd"], L["qd_input"]
    wq, wn = (k >= 100) & (k < 200), (k >= 250) & (k < 450)
    out = ~(wq | wn)
    assert np.array_equal(qi[out], q[out]) and np.array_equal(qdi[out], qd[out])
    assert np.allclose(qi[wq] / res, np.round(qi[wq] / res), atol=1e-6) and np.abs(qi[wq] - q[wq]).max() <= res / 2
    assert np.allclose(qdi[wq] / vres, np.round(qdi[wq] / vres), atol=1e-6)
    assert (qi[wq] != q[wq]).mean() > 0.9
    e = qi[wn] - q[wn]
    assert np.allclose(np.std(e[:, :2], axis=0), 1e-3, rtol=0.2) and (e[:, 2:] == 0).all()
    assert np.allclose(np.std((qdi[wn] - qd[wn])[:, :2], axis=0), 0.01, rtol=0.2)


def test_jitter_moves_the_servo_instants_within_the_bound():
    ex = Experiment(_sc([{"kind": "jitter", "amplitude": 0.0005, "t_start": 0.2, "duration": 0.4}], duration=0.8))
    L = ex.run().log
    off = (L["t_servo"] - L["t"]) / 0.0005  # in physics steps
    assert np.allclose(off, np.round(off), atol=1e-6)
    off = np.round(off)
    w = (L["t"] >= 0.2 - 1e-9) & (L["t"] < 0.6 - 1e-9)
    assert (off[~w] == 0).all() and set(np.unique(off[w])) == {-1.0, 0.0, 1.0}
    assert (off[w] != 0).mean() > 0.5
    assert ex.plant.data.time == pytest.approx(0.8, abs=1e-9)  # the physics grid is kept


def test_fault_windows_are_shaded_in_the_figures(tmp_path):
    import matplotlib.pyplot as plt

    from multicontact import plots
    from multicontact.runlog import annotate
    sc = _sc([{"kind": "bias", "target": "wrist", "value": 1.0, "t_start": 0.1, "duration": 0.1},
              {"kind": "zero", "t_start": 0.25}], duration=0.4)
    L = annotate(_run(sc), sc)
    assert L["fault_names"].tolist() == ["bias:wrist", "zero:all"]
    fig, axs = plt.subplots(2, 1, squeeze=False)
    plots._shade_faults(axs, L)
    for ax in axs.ravel():  # one span per window, the open-ended one cut at the log's end
        spans = [p.get_x() for p in ax.patches], [p.get_x() + p.get_width() for p in ax.patches]
        assert np.allclose(spans[0], [0.1, 0.25]) and np.allclose(spans[1], [0.2, L["t"][-1]])
    assert [t.get_text() for t in axs[0, 0].legend().get_texts()] == ["fault: bias:wrist", "fault: zero:all"]
    plt.close(fig)
    assert all(p.stat().st_size > 1000 for p in plots.make_figures(L, tmp_path, steps=False))
