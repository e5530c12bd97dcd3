"""Issue 10's two scenarios in the simulation (scenarios/make_contact.toml, lose_contact.toml): the
controller's contact life cycle and torque limits driven from scenario keys, on the PUMA560 in
MuJoCo with its joint friction and 0.6 N^2 sensor noise.

* make contact: the table tip approaches from 2 cm, is detected within 2 servo periods of the
  true force crossing the touch threshold, its first force peak stays below 1.5x the 10 N command,
  it is loaded, held, released and the tool returns to its start height;
* lose contact: the board retracts 20 mm for 0.3 s; the contact is declared lost within 2 servo
  periods (4 ms) of the true force falling, held, approached again after hold_time and loaded
  again without divergence;
* |tau| never beyond the controller's limits; with the noise off, the other contact moves
  <= 0.5 N when one joins or leaves (with the noise on, its force ripple alone is about that); with
  it on, paired with the same scene without the event (counterfactual.py): make_contact's join and
  its release with the posture's ramped return within 0.5 N (1.04 N with the return at once);
  lose_contact's loss and re-contact (its command ramped in, recontact_ramp_time; three seeds) within
  0.5 N, and the mechanism the ramp removes (the returning board's command broke the joints loose);
* the scenario's `reapproach` and `return_time` are the controller's life cycle (reapproach_speed,
  return_time), not the loop's;
* the scenario keys: defaults from the controller, bad values named; the loop's schedule and its
  logs (phase, applied desired force, torque scaling); no heap allocation per cycle through every
  phase and the torque-limit scaling.
"""
import math
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import multicontact as mc
from multicontact.experiment import Experiment
from multicontact.metrics import APPROACHING, FREE, LOADED, LOST, RELEASING, TOUCHING, compute_metrics
from multicontact.scenario import SCENARIO_DIR, ScenarioError, load_scenario, parse_scenario


def _run(name, **edit):
    sc = load_scenario(name)
    for k, v in edit.items():
        if k == "noise":
            for s in sc.sensors.values():
                s.noise_variance = v
        elif k == "limits":
            sc.robot.torque_limits = v
        elif k == "posture_kp":
            sc.posture.kp = v
        else:
            raise KeyError(k)
    L = Experiment(sc).run().log
    return sc, L, compute_metrics(L)


def _transitions(p):
    k = np.r_[0, np.where(np.diff(p) != 0)[0] + 1]
    return [int(p[i]) for i in k]


@pytest.fixture(scope="module")
def make_contact():
    return _run("make_contact")


@pytest.fixture(scope="module")
def lose_contact():
    return _run("lose_contact")


def test_make_contact_detects_loads_releases_and_returns(make_contact):
    sc, L, met = make_contact
    p = L["contact_phase"][:, 0]
    assert _transitions(p) == [FREE, APPROACHING, TOUCHING, LOADED, RELEASING, FREE]
    assert (L["contact_phase"][:, 1] == -1).all()  # the board: no life cycle, always in contact
    (det,), (rel,) = met["lifecycle"]["table"]["detections"], met["lifecycle"]["table"]["releases"]
    assert abs(det["delay_periods"]) <= 2  # goal: within 2 servo periods of the true force crossing
    assert det["peak_ratio"] <= 1.5 and det["first_peak"] > 0.9 * 10.0  # goal <= 1.5x the command
    t = L["t"]
    # the approach moves the tip down (2 cm/s commanded; a P loop on the speed against joint stiction)
    z = L["contact_point"][:, 0, 2]
    app = (t > 0.8) & (t < 1.6)
    speed = -np.polyfit(t[app], z[app], 1)[0]
    assert 0.01 < speed <= 0.0205, speed
    # loaded: the true force holds the 10 N command before the release
    hold = (t > 3.0) & (t < 3.5)
    assert abs(np.mean(L["f_true"][hold, 0]) - 10.0) < 1.0
    assert np.all(L["f_desired_applied"][p == FREE, 0] == 0.0)
    # released: free, no force, the posture brings the tool back up to its start height
    assert np.all(L["f_true"][t > 4.0, 0] == 0.0)
    assert abs(z[-1] - z[0]) < 5e-4, (z[0], z[-1])  # 0.32 mm (the posture's reference ramped over return_time)
    # the controller's return starts in the cycle the row leaves: no cycle of the posture's PD stepping by the
    # 2 cm offset (the loop's ramp started a cycle later: that cycle's 71 N m step hit the limit, posture-scaled)
    assert (L["torque_scaling"] == 1.0).all() and met["torque_limits"]["max_ratio"] < 0.9  # 0.83x, none scaled


def test_lose_contact_declares_holds_reapproaches_and_remakes(lose_contact):
    sc, L, met = lose_contact
    p = L["contact_phase"][:, 1]
    assert _transitions(p) == [APPROACHING, TOUCHING, LOADED, LOST, APPROACHING, TOUCHING, LOADED]
    lc = met["lifecycle"]["board"]
    (loss,) = lc["losses"]
    # goal: lost within 4 ms = 2 periods; the reading alone falls in the cycle the true force does: 0
    assert loss["delay_periods"] == 0 and loss["remade"]
    assert 1.5 <= loss["t"] <= 1.5 + 0.004
    # held for hold_time, then approached again at approach_speed (the loop's schedule)
    t = L["t"]
    lost = t[p == LOST]
    assert lost[-1] - lost[0] == pytest.approx(sc.contacts[1].hold_time, abs=0.003)
    re = lc["detections"][1]
    assert 1.8 <= re["t"] < 1.85 and re["peak_ratio"] <= 1.5  # the returning board, detected at once
    # re-contact without divergence: loaded again, the force back within 1.5 N of the command by the end
    assert abs(np.mean(L["f_true"][t > 3.2, 1]) - 10.0) < 1.5
    assert np.isfinite(L["tau"]).all() and not (L["status"].astype(np.int64) & int(mc.Status.SAFE_STOP)).any()
    lost_bit = (L["status"].astype(np.int64) & int(mc.Status.CONTACT_LOST)) != 0
    np.testing.assert_array_equal(lost_bit, p == LOST)


def test_the_scenarios_reapproach_and_return_are_the_controllers():
    # one path: `reapproach` is the controller's reapproach_speed (= approach_speed; false: 0, it stays lost),
    # `return_time` its ContactLifecycle.return_time; the loop only calls approach() / release() at their cycles
    sc = load_scenario("lose_contact")
    assert Experiment(sc, duration=0.01).ctrl.contact_lifecycle("board").reapproach_speed == sc.contacts[1].approach_speed
    sc.contacts[1].reapproach = False
    assert Experiment(sc, duration=0.01).ctrl.contact_lifecycle("board").reapproach_speed == 0.0
    p = Experiment(sc).run().log["contact_phase"][:, 1]
    assert _transitions(p) == [APPROACHING, TOUCHING, LOADED, LOST]
    sc = load_scenario("make_contact")
    assert Experiment(sc, duration=0.01).ctrl.contact_lifecycle("table").return_time == sc.contacts[0].return_time == 1.0


@pytest.mark.parametrize("name", ["make_contact", "lose_contact"])
def test_torque_within_the_limits(name, make_contact, lose_contact):
    sc, L, met = {"make_contact": make_contact, "lose_contact": lose_contact}[name]
    lim = np.asarray(sc.robot.torque_limits, float)
    np.testing.assert_array_equal(L["torque_limits"], lim)
    assert np.all(np.abs(L["tau"]) <= lim + 1e-9)
    assert met["torque_limits"]["cycles_beyond"] == 0 and met["torque_limits"]["max_ratio"] <= 1.0


def test_tight_limits_scale_with_priority_and_hold_the_bound():
    sc, L, met = _run("lose_contact", limits=[40.0, 50.0, 10.0, 0.2, 2.0, 2.0])
    lim = np.array([40.0, 50.0, 10.0, 0.2, 2.0, 2.0])
    st = L["status"].astype(np.int64)
    scaled = (L["torque_scaling"] < 1).any(axis=1)
    bits = int(mc.Status.POSTURE_LIMITED | mc.Status.TASK_LIMITED | mc.Status.CONTACT_LIMITED)
    assert scaled.any() and np.all(((st & bits) != 0) == scaled)  # a scaling is reported, and only then
    ok = (st & int(mc.Status.TORQUE_CLIPPED)) == 0
    assert np.all(np.abs(L["tau"][ok]) <= lim + 1e-9)  # |tau| within the limits unless clipped, and ...
    assert np.all(np.abs(L["tau"]) <= lim + 1e-9)  # ... a clipped torque is at the limit
    # priority: a scaled contact command means the tasks and the posture were scaled to 0 first
    c = L["torque_scaling"][:, 0] < 1
    assert np.all(L["torque_scaling"][c, 1:] == 0.0)
    assert met["torque_limits"]["limited_cycles"] == int(scaled.sum())


@pytest.mark.parametrize("name", ["make_contact", "lose_contact"])
def test_others_barely_move_when_a_contact_joins_or_leaves(name):
    # noise off: the other contact's force change is the join / leave itself (with the 0.6 N^2
    # noise fed back its 50 ms smoothed force ripples by about as much as the goal allows); make
    # contact without the posture's return after the release (a motion of its own, which slides
    # the board tip 2 cm up the board within the 0.5 s window: 1.0 N)
    sc, L, met = _run(name, noise=0.0, **({"posture_kp": 0.0} if name == "make_contact" else {}))
    (c,) = met["lifecycle"].values()
    events = [e for kind in ("detections", "losses", "releases") for e in c[kind] if e["others"]]
    assert len(events) == 2, events
    for e in events:
        assert max(e["others"].values()) <= 0.5, e


def test_what_a_join_or_leave_causes_paired_with_the_run_without_it(make_contact, lose_contact):
    # issue 10's "the other contacts move <= 0.5 N when a contact joins or leaves", read causally: the same
    # scene and seeds without the event's cause (counterfactual.py), the other contact's smoothed true force
    # of both runs differenced (the 0.6 N^2 noise fed back ripples it by ~0.5 N with no event at all)
    from multicontact.counterfactual import counterfactual_scenario, paired_lifecycle_metrics
    sc, L, met = make_contact
    life = paired_lifecycle_metrics(sc, L)["lifecycle"]["table"]
    (join,), (rel,) = life["detections"], life["releases"]
    assert join["others_paired"]["board"] <= 0.5 < join["others"]["board"]  # 0.14 N paired, 0.68 N unpaired
    assert join["others_paired_before"]["board"] < 0.2  # the approach's own effect before the touch
    # the release and the posture's ramped return (return_time = 1 s): the runs part at the release
    assert rel["others_paired"]["board"] <= 0.5 and rel["others_paired_before"]["board"] < 0.02
    no_ramp = sc.replace(contacts=[c if c.name != "table" else type(c)(**{**vars(c), "return_time": 0.0})
                                   for c in sc.contacts])
    (rel0,) = paired_lifecycle_metrics(no_ramp)["lifecycle"]["table"]["releases"]
    assert rel0["others_paired"]["board"] > 0.8  # the posture's 2 cm step at once: 1.04 N
    assert counterfactual_scenario(sc, "join", "table", join["t"]).contacts[0].approach_at > sc.duration
    sc, L, met = lose_contact
    life = paired_lifecycle_metrics(sc, L)["lifecycle"]["board"]
    (loss,), (first, re) = life["losses"], life["detections"]
    assert "others_paired" not in first  # the approach at t = 0 has no run without it to compare
    assert loss["others_paired_before"]["table"] < 0.02  # the runs part when the board steps away
    # the loss, read up to the re-approach (the next event): 0.30 N, within the goal; the re-contact, paired
    # with the run whose board never returns (both lost, held and re-approached alike: 0.03 N apart before
    # it), with the re-made row's command ramped in (recontact_ramp_time): 0.33 N (0.87 N without the ramp)
    assert loss["others_paired"]["table"] <= 0.5 and re["others_paired"]["table"] <= 0.5
    assert re["others_paired_before"]["table"] < 0.1
    assert counterfactual_scenario(sc, "loss", "board", loss["t"]).faults == []
    (away,) = counterfactual_scenario(sc, "recontact", "board", re["t"]).faults
    assert away.t_start == sc.faults[0].t_start and away.t_end == np.inf
    # without the ramp the re-contact was a step input disturbance on the table's row: its AOB's active state
    # fell by 0.7 m/s^2 within 0.2 s (0.52 -> -0.20); with it, it moves as in the run whose board never returns
    from multicontact.metrics import smooth
    L1 = Experiment(counterfactual_scenario(sc, "recontact", "board", re["t"])).run().log
    t = L["t"]
    k0, k1 = np.searchsorted(t, re["t"]), np.searchsorted(t, re["t"] + 0.2)
    p, p1 = smooth(L["active_state"][:, 0]), smooth(L1["active_state"][:, 0])
    assert abs(p[k0] - p[k1]) < 0.3 and abs(p1[k0] - p1[k1]) < 0.4  # 0.56 -> 0.48; 0.59 -> 0.86


def _recontact(seed=None, ramp=None, noise=None):
    """lose_contact's re-contact: (its paired event, the log, the touch's cycle); ramp: the board's
    recontact_ramp_time (None: the controller's default, 0.2 s), noise: every sensor's variance (None: the scene's)."""
    from multicontact.counterfactual import paired_lifecycle_metrics
    data = _data()
    if seed is not None:
        data["seed"] = seed
    if ramp is not None:
        data["contacts"][1]["recontact_ramp_time"] = ramp
    if noise is not None:
        for s in data["sensors"].values():
            s["noise_variance"] = noise
    sc = parse_scenario(data)
    L = Experiment(sc).run().log
    (_, re) = paired_lifecycle_metrics(sc, L)["lifecycle"]["board"]["detections"]
    return re, L, int(np.searchsorted(L["t"], re["t"] - 1e-9))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_recontact_moves_the_other_contact_within_the_goal(seed):
    # issue 10's goal at lose_contact's re-contact, paired with the run whose board never returns, over three
    # noise seeds (1 is the scene's): 0.33, 0.33, 0.34 N (0.87, 0.76, 0.76 N with the command in full at once);
    # the touch seen in the cycle the true force crossed, the first peak 1.10-1.13x
    re, L, k = _recontact(seed)
    assert re["others_paired"]["table"] <= 0.5 and re["others_paired_before"]["table"] < 0.1
    assert abs(re["delay_periods"]) <= 2 and re["peak_ratio"] <= 1.5


def test_the_recontact_pushed_the_table_through_the_joints_the_board_row_broke_loose():
    # the mechanism (contact_lifecycle.hpp, the re-contact note): the board's mount springs back onto the held
    # tip; its force rises 7.5 -> 10.8 N within 10 ms of the touch, which the board's observer, restarted at the
    # touch, takes as an input disturbance (its active state 0 -> 7 m/s^2, ramp or not). Applied in full at once,
    # its command swings joint 1's torque by 73 N m within 30 ms, joint 1 breaks loose (0.077 rad/s) and joint 6
    # slides (0.14 rad/s); the table dips 0.87 N. Ramped in, joint 1's torque swings 7.6 N m, joint 1 stays stuck,
    # joint 6 slides 0.018 rad/s.
    full, Lf, kf = _recontact(ramp=0.0)
    ramped, Lr, kr = _recontact()
    assert kf == kr
    w = slice(kf, kf + 15)
    for L in (Lf, Lr):
        assert L["active_state"][w, 1].max() > 5.0 and L["f_true"][w, 1].max() > 10.0
    assert np.ptp(Lf["tau"][w, 0]) > 40.0 and np.abs(Lf["qd"][w, 0]).max() > 0.02
    assert np.ptp(Lr["tau"][w, 0]) < 15.0 and np.abs(Lr["qd"][w, 0]).max() < 1e-4
    assert np.abs(Lf["qd"][w, 5]).max() > 3 * np.abs(Lr["qd"][w, 5]).max()
    assert full["others_paired"]["table"] > 0.7 and ramped["others_paired"]["table"] <= 0.5


def test_the_tables_drift_while_the_board_is_held_is_the_joints_stiction(lose_contact):
    # what the loss does to the table (lose_contact, paired with the run without the fault): the PUMA's
    # Coulomb joint friction (plant only) sticks or slides differently once the board's row is a damping
    # hold: joint 1 (26 N m) slides in 80 % of the fault-free run's cycles and sticks in all of the hold's.
    # Without that friction the decoupling holds on the plant too: the table moves < 0.05 N (0.01 N) while
    # the board is lost and held, with the same noise
    from multicontact.metrics import smooth
    sc, L, met = lose_contact
    ref = Experiment(sc.replace(faults=[])).run().log
    t = L["t"]
    hold = (t > 1.52) & (t < 1.70)
    stuck = lambda X: np.mean(np.abs(X["qd"][hold, 0]) < 1e-5)
    assert stuck(L) == 1.0 and stuck(ref) < 0.5
    d = smooth(L["f_true"][:, 0]) - smooth(ref["f_true"][:, 0])
    assert np.max(np.abs(d[(t >= 1.5) & (t < 1.8)])) > 0.3  # 0.49 N
    data = _data()
    data["robot"]["joint_coulomb"] = False
    free = parse_scenario(data)
    L, ref = Experiment(free).run().log, Experiment(free.replace(faults=[])).run().log
    d = smooth(L["f_true"][:, 0]) - smooth(ref["f_true"][:, 0])
    assert np.max(np.abs(d[(t >= 1.5) & (t < 1.8)])) < 0.05


def test_the_board_sensors_noise_reaches_the_table_through_the_wrist_sensor():
    # with the table's load cell noise-free and the board's sensor noisy (0.6 N^2), and the re-made row's command
    # in full at once (recontact_ramp_time 0), the re-contact moves the table 0.34 N with the board read by the
    # wrist sensor (which also reads the table tip's friction along the board's normal) and 0.01 N with the
    # board read by a load cell under its plate; the loss 0.00 N in both. With the scene's ramp, on the wrist
    # sensor: 0.00 N. (The cell, under the mount's step back, rings and sees the touch 3 periods after the true
    # force: the reason the scene keeps the wrist sensor.)
    from multicontact.counterfactual import paired_lifecycle_metrics

    def board_events(cell, ramp=0.0):
        data = _data()
        data["contacts"][1]["recontact_ramp_time"] = ramp
        data["sensors"]["table_cell"]["noise_variance"] = 0.0
        if cell:
            data["sensors"]["board_cell"] = {"type": "load_cell", "object": "board", "noise_variance": 0.6}
            data["contacts"][1]["sensor"] = "board_cell"
            data["sensors"]["wrist"]["noise_variance"] = 0.0
        life = paired_lifecycle_metrics(parse_scenario(data))["lifecycle"]["board"]
        (loss,), (_, re) = life["losses"], life["detections"]
        return loss["others_paired"]["table"], re["others_paired"]["table"], re["delay_periods"]

    wrist, cell, ramped = board_events(False), board_events(True), board_events(False, 0.2)
    assert wrist[0] < 0.05 and cell[0] < 0.05 and ramped[0] < 0.05
    assert wrist[1] > 0.2 and cell[1] < 0.05 and ramped[1] < 0.05
    assert cell[2] == 3 and wrist[2] <= 2 and ramped[2] <= 2


def test_detection_before_the_true_crossing_is_negative_and_loss_delay_counts_periods():
    from multicontact.metrics import lifecycle_metrics
    n = 200
    t = np.arange(n) * 0.002
    ph = np.full((n, 2), -1.0)
    ph[:, 0] = APPROACHING
    ph[100:, 0] = TOUCHING
    ph[101:, 0] = LOADED
    ph[150:, 0] = LOST
    ft = np.zeros((n, 2))
    ft[102:140, 0] = 10.0  # crosses the threshold 2 cycles after the touch was seen
    ft[:, 1] = 5.0
    L = {"t": t, "contact_phase": ph, "f_true": ft, "f_desired": np.full((n, 2), 10.0),
         "f_desired_applied": np.where(ph >= LOADED, 10.0, 0.0), "touch_threshold": np.array([3.0, np.nan]),
         "loss_fraction": np.array([0.2, np.nan]), "contact_names": np.array(["a", "b"])}
    (d,), (l,) = lifecycle_metrics(L)["a"]["detections"], lifecycle_metrics(L)["a"]["losses"]
    assert d["delay_periods"] == -2 and d["first_peak"] == 10.0 and d["peak_ratio"] == 1.0
    assert l["delay_periods"] == 10 and not l["remade"]  # the force fell at 140, declared at 150
    assert d["others"] == {"b": 0.0} and "b" not in lifecycle_metrics(L)


# ---------------------------------------------------------------------------- scenario keys
def _data(name="lose_contact"):
    return tomllib.loads((SCENARIO_DIR / f"{name}.toml").read_text())


def test_lifecycle_defaults_come_from_the_controller():
    sc = parse_scenario(_data())
    c, ref = sc.contacts[0], mc.ContactLifecycle()
    assert c.lifecycle is False and sc.contacts[1].lifecycle is True
    for k in ("k_sigma", "ramp_time", "release_time", "loss_fraction", "loss_speed", "hold_time", "hold_speed",
              "max_normal_speed", "normal_damping", "touch_speed_tol", "max_approach_speed", "fast_loss_fraction",
              "loss_confirm_speed", "return_time"):
        assert getattr(sc.contacts[1], k) == pytest.approx(getattr(ref, k)), k
    ex = Experiment(sc, duration=0.01)
    p = ex.ctrl.contact_lifecycle("board")
    assert p.enabled and p.period == sc.timing.control_dt and p.noise_variance == 0.6 and p.approach_gain == 200.0
    assert not ex.ctrl.contact_lifecycle("table").enabled
    np.testing.assert_array_equal(ex.ctrl.torque_limits, sc.robot.torque_limits)


@pytest.mark.parametrize("edit, key, msg", [
    (("contacts", 1, "release_at", 0.0), "contacts[1].release_at", "after approach_at"),
    (("contacts", 1, "approach_speed", 0.5), "contacts[1].approach_speed", "max_approach_speed"),
    (("contacts", 1, "loss_fraction", -0.1), "contacts[1].loss_fraction", "> 0"),
    (("contacts", 0, "release_at", 1.0), "contacts[0].release_at", "only with lifecycle = true"),
    (("robot", None, "torque_limits", "some"), "robot.torque_limits", "\"none\", \"model\""),
    (("robot", None, "torque_limits", [1.0, -2.0]), "robot.torque_limits[1]", "> 0"),
])
def test_bad_keys_are_named(edit, key, msg):
    d = _data()
    table, i, k, v = edit
    (d[table][i] if i is not None else d[table])[k] = v
    with pytest.raises(ScenarioError) as e:
        parse_scenario(d, "f.toml")
    assert e.value.key == key and msg in e.value.message


def test_controller_errors_name_the_key():
    d = _data()
    d["contacts"][1]["loss_fraction"] = 1.5  # the controller's own check: (0, 1)
    with pytest.raises(ScenarioError, match=r"\[contacts\[1\]\].*loss_fraction"):
        Experiment(parse_scenario(d, "f.toml"), duration=0.01)
    d = _data()
    d["robot"]["torque_limits"] = [10.0, 10.0]
    with pytest.raises(ScenarioError, match=r"\[robot.torque_limits\].*6 actuated"):
        Experiment(parse_scenario(d, "f.toml"), duration=0.01)


def test_model_limits_and_none():
    d = _data()
    d["robot"]["torque_limits"] = "model"
    ex = Experiment(parse_scenario(d, "f.toml"), duration=0.01)
    assert np.all(np.isinf(ex.ctrl.torque_limits))  # the PUMA file has no actuatorfrcrange
    # the Panda's file has them: "model" (the default, as the controller's) applies them, "none" removes them
    d = tomllib.loads(Path(load_scenario("panda_whole_arm").path).read_text())
    assert "torque_limits" not in d.get("robot", {})
    ex = Experiment(parse_scenario(d, "f.toml"), duration=0.01)
    np.testing.assert_array_equal(ex.ctrl.torque_limits, [87, 87, 87, 87, 12, 12, 12])
    d["robot"]["torque_limits"] = "none"
    ex = Experiment(parse_scenario(d, "f.toml"), duration=0.01)
    assert np.all(np.isinf(ex.ctrl.torque_limits))


def test_scenario_without_lifecycle_is_unchanged():
    # the new keys at their defaults: the paper's scene runs exactly as before (no phase, no scaling)
    L = Experiment(load_scenario("paper_4_2_static"), duration=0.2).run().log
    assert (L["contact_phase"] == -1).all() and (L["torque_scaling"] == 1).all()
    np.testing.assert_array_equal(L["f_desired_applied"], L["f_desired"])
    assert np.all(np.isinf(L["torque_limits"])) and np.all(np.isnan(L["touch_threshold"]))


# ---------------------------------------------------------------------------- heap allocations
#: the two scenes compressed into the allocation test's counted cycles (0.1-0.9 s): an approach,
#: touch, load and release (make), a loss, hold, re-approach and re-contact under tight limits (lose)
_ALLOC = {
    "make_alloc": ("make_contact", [('gap = 0.02 ', 'gap = 0.002'), ('approach_at = 0.5 ', 'approach_at = 0.12'),
                                    ('release_at = 3.5 ', 'release_at = 0.5')]),
    "lose_alloc": ("lose_contact", [('t_start = 1.5', 't_start = 0.3'),
                                    ('torque_limits = [74.0, 91.0, 17.2, 0.32, 3.7, 4.2]',
                                     'torque_limits = [40.0, 50.0, 10.0, 0.2, 2.0, 2.0]')]),
}


def test_no_heap_allocation_per_cycle_through_every_phase(tmp_path):
    from test_closed_loop import _COUNTER_C, _DRIVER
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.fail("a C compiler is needed to build the allocation counter")
    names = []
    for out, (src, subs) in _ALLOC.items():
        text = (SCENARIO_DIR / f"{src}.toml").read_text()
        for a, b in subs:
            assert a in text, a
            text = text.replace(a, b)
        p = tmp_path / f"{out}.toml"
        p.write_text(text)
        names.append(str(p))
        L = Experiment(load_scenario(p), duration=1.0).run().log  # the phases do happen in 0.1-0.9 s
        ph = L["contact_phase"][50:451]
        seen = set(np.unique(ph[ph >= 0]).astype(int))
        assert seen == ({APPROACHING, TOUCHING, LOADED, RELEASING, FREE} if out == "make_alloc" else
                        {APPROACHING, TOUCHING, LOADED, LOST}), (out, seen)
        if out == "lose_alloc":
            assert (L["torque_scaling"][50:451] < 1).any()
            # the re-contact after the loss, its command ramping in (recontact_ramp_time, the default 0.2 s)
            k_lost, k_touch = np.argmax(ph[:, 1] == LOST), np.argmax(ph[:, 1] == TOUCHING)
            assert 0 < k_lost < k_touch and k_touch + 100 < len(ph)
    lib = tmp_path / "libmccount.so"
    (tmp_path / "count.c").write_text(_COUNTER_C)
    subprocess.run([cc, "-O1", "-shared", "-fPIC", "-o", str(lib), str(tmp_path / "count.c")], check=True)
    pkg = str(Path(mc.__file__).resolve().parents[1])
    env = dict(os.environ, LD_PRELOAD=str(lib), PYTHONPATH=os.pathsep.join([pkg, os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run([sys.executable, "-c", _DRIVER, str(lib), *names], capture_output=True, text=True,
                       env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    lines = [l.split() for l in r.stdout.splitlines()]
    assert [l[0] for l in lines] == names, r.stdout
    for name, one, many in lines:
        assert int(one) == int(many) == 0, (name, one, many)


def test_the_counterfactual_removes_the_cause_of_each_kind_of_event():
    # which run an event is paired with (counterfactual.py), without simulating: a re-contact after a
    # spike alone has no run that differs by the re-contact alone (a spike has no end to remove), so it is
    # not paired; a first join after a fault on another contact started is caused by its schedule, not
    # by the fault: its counterfactual never approaches and keeps the faults
    import copy
    from multicontact.counterfactual import counterfactual_scenario
    sc = load_scenario("lose_contact")
    (away,) = sc.faults
    spike = copy.copy(away)
    spike.kind = "spike"
    only_spike = sc.replace(faults=[spike])
    assert counterfactual_scenario(only_spike, "recontact", "board", away.t_start + 1.0) is None
    assert counterfactual_scenario(only_spike, "loss", "board", away.t_start + 0.01).faults == []
    (extended,) = counterfactual_scenario(sc, "recontact", "board", away.t_start + 1.0).faults
    assert extended.t_end == np.inf
    assert counterfactual_scenario(sc, "recontact", "board", away.t_start - 0.1) is None  # before the fault
    late = sc.replace(contacts=[type(c)(**{**vars(c), "approach_at": away.t_start + 0.5}) if c.name == "table"
                                else c for c in sc.contacts])
    cf = counterfactual_scenario(late, "join", "table", away.t_start + 0.6)
    assert cf.faults == late.faults and [c.approach_at for c in cf.contacts if c.name == "table"] == [
        late.duration + 1.0]
    assert counterfactual_scenario(sc, "loss", "board", away.t_start - 0.1) is None  # no fault had started


def test_lose_contact_without_noise():
    # the README's lose_contact figures without sensor noise (every sensor's noise_variance 0): lost in the cycle
    # the true force fell, the table moved 0.21 N at the loss (paired; 0.23 N unpaired) and 0.10 N at the
    # re-contact (paired; 0.01 N unpaired): the noise, not the events, makes most of the noisy figures
    from multicontact.counterfactual import paired_lifecycle_metrics
    data = _data()
    for s in data["sensors"].values():
        s["noise_variance"] = 0.0
    sc = parse_scenario(data)
    life = paired_lifecycle_metrics(sc)["lifecycle"]["board"]
    (loss,), (_, re) = life["losses"], life["detections"]
    assert loss["delay_periods"] == 0 and loss["remade"]
    assert loss["others_paired"]["table"] <= 0.3 and loss["others"]["table"] <= 0.3
    assert re["others_paired"]["table"] <= 0.15 and re["others"]["table"] <= 0.05
