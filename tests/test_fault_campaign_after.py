"""The fault campaign with issue 10's protections on (campaigns/paper_4_2_static_faults.toml's [set]: the
controller's torque limits = the report's tau_limit, every contact under its life cycle): five of its
cases in this process (and two without the protections), against the goals of issue 10.

* the retracting table (20 mm for 0.3 s): declared lost within 2 servo periods (4 ms, the goal) of the
  true force falling (the fast loss test; without it 3 periods), held, approached again, made again
  by the returning table, with no false loss in its push or the unloading after it; the force 1 s after the fault ends within 1 N of the
  case without the fault (paired, per contact);
* the same with the plant's torque clipped at the campaign's limits: the same outcome;
* frozen readings for 0.2 s: the sensor-fault safe stop is reported (SAFE_STOP);
* in every case: no divergence, |tau| within the limits, zero cycles with status OK and a torque beyond
  them.  Without the protections (the [set] keys removed), the retracting table commands 213 N m
  (3x the largest limit), 89 cycles of it with status OK, and is not recovered.
"""
import numpy as np
import pytest

import multicontact as mc
from multicontact.campaign import load_campaign, run_one
from multicontact.experiment import Experiment
from multicontact.metrics import LOADED, LOST, compute_metrics

CASES = ("table_retracts_20mm", "torque_clip_table_retracts_20mm", "frozen_0.2s")


@pytest.fixture(scope="module")
def campaign():
    return load_campaign("paper_4_2_static_faults")


def _run(campaign, case):
    run = next(r for r in campaign.runs() if r["case"] == case)
    return run, campaign.scenario(run)


def test_the_campaign_turns_the_protections_on(campaign):
    run, sc = _run(campaign, "none")
    assert sc.robot.torque_limits == campaign.report["tau_limit"]
    assert all(c.lifecycle for c in sc.contacts) and all(c.reapproach for c in sc.contacts)


@pytest.mark.parametrize("case", CASES)
def test_case_meets_issue_10s_goals(campaign, case):
    run, sc = _run(campaign, case)
    row = run_one(campaign, run)
    assert row["status"] == "ok", row["message"]
    lim = np.asarray(campaign.report["tau_limit"])
    assert row["ok_beyond_limits"] == 0 and row["max_tau"] <= lim.max() + 1e-9
    if case.startswith("frozen"):
        assert row["safe_stop"] == 1.0 and "SAFE_STOP" in row["status_seen"]
        return
    assert row["recovered"] == 1.0 and row["safe_stop"] == 0.0
    L = Experiment(sc).run().log
    assert np.all(np.abs(L["tau"]) <= lim + 1e-9)
    p = L["contact_phase"][:, 1]  # the table
    t = L["t"]
    assert (p[(t > 2.0) & (t < 2.3)] == LOST).any() and p[-1] == LOADED
    loss = [x for x in compute_metrics(L)["lifecycle"]["table"]["losses"] if x["t"] >= 2.0]
    # the fast loss test on the reading alone (below its 5-period low-pass's level): in the cycle the true
    # force fell, 0 periods (1 with the mean of two readings alone); the slow level alone (loss_fraction
    # 0.1 x 5 N = 0.5 N, within the noise of the mean of two readings, sigma 0.55 N) took 3
    assert loss[0]["t"] <= 2.0 + 0.01 and loss[0]["delay_periods"] == 0 and loss[-1]["remade"]
    # lost once: the returning table pushes the tip away at > loss_speed with 36 N (no loss: the force is
    # above the command; the speed test alone declared it lost) and the unloading from that push is no
    # fast loss (the reading falls slower than its 5-period low-pass follows)
    assert len(loss) == 1
    assert row["paired_after"] <= 1.0
    sc.contacts[1].fast_loss_fraction = 0.0  # the slow level alone
    slow = [x for x in compute_metrics(Experiment(sc).run().log)["lifecycle"]["table"]["losses"] if x["t"] >= 2.0]
    assert slow[0]["delay_periods"] >= loss[0]["delay_periods"] + 1


def _without_protections(campaign):
    import copy
    c = copy.deepcopy(campaign)
    for k in ("robot.torque_limits", "contacts.*.lifecycle", "contacts.*.approach_speed", "contacts.*.approach_gain",
              "contacts.*.loss_fraction", "contacts.*.approach_timeout"):
        c.base.pop(k)
    return c


def test_the_limits_do_not_bind_the_fault_free_run_without_protections(campaign):
    # tau_limit is 1.2x the fault-free peaks of the build that wrote the campaign; today's fault-free run
    # without the protections stays below it on every joint (0.84-0.99 of it), so the "before" column's
    # cycles beyond the limits are the faults'
    c = _without_protections(campaign)
    run, sc = _run(c, "none")
    L = Experiment(sc).run().log
    ratio = np.abs(L["tau"]).max(axis=0) / np.asarray(campaign.report["tau_limit"])
    assert ratio.max() < 1.0 and ratio.min() > 0.8, ratio


def test_without_the_protections_the_retracting_table_commands_huge_torques(campaign):
    c = _without_protections(campaign)
    run, sc = _run(c, "table_retracts_20mm")
    assert sc.robot.torque_limits == "model" and not any(x.lifecycle for x in sc.contacts)  # the PUMA file: none
    row = run_one(c, run)
    assert row["max_tau"] > 3 * max(campaign.report["tau_limit"]) and row["ok_beyond_limits"] > 0  # 213 N m, 89 cycles
    assert row["recovered"] == 0.0
    assert "CONTACT_LOST" not in row["status_seen"]


def test_a_load_cell_under_a_retracting_mount_is_lost_when_its_reading_falls(campaign):
    # the forearm is read by a load cell under its plate: when the mount steps away the plate rings
    # (775 rad/s), the cell reads 3.5, 32, 12 N after the contact force fell to 0, then -1.9 N; no test
    # on the reading can see the loss before that cycle. Declared in it (the reading alone below
    # min(0.5 y_slow, y_slow - sqrt(2) k sigma)): 3 periods (6 ms) after the true force fell, 0 after the
    # reading; the mean of the last two, 4 periods (the goal, 4 ms, is missed by the sensor's own lag)
    run, sc = _run(campaign, "forearm_object_retracts_20mm")
    L = Experiment(sc).run().log
    t, ph = L["t"], L["contact_phase"][:, 0]
    k_lost = int(np.argmax((ph == LOST) & (t >= 2.0)))
    k_fell = int(np.argmax((L["f_true"][:, 0] < 0.5) & (t >= 2.0)))
    k_read = int(np.argmax((L["f_measured"][:, 0] < 0.5) & (t >= 2.0)))
    assert k_read - k_fell == 3 and k_lost == k_read
    assert L["f_measured"][k_fell + 1, 0] > 20.0  # the ringing cell
    (loss,) = compute_metrics(L)["lifecycle"]["forearm"]["losses"]
    assert loss["delay_periods"] == 3 and loss["remade"]


def test_all_readings_zero_is_a_loss_not_a_ride_through(campaign):
    # zero readings for 0.2 s (exactly 0.0, no noise): with the life cycle every contact is declared lost at
    # the first or second zero, held, re-approached once readings return and made again, no safe stop. A zero can also
    # be a real loss, which the first zero sample cannot tell from a dead sensor; riding through instead
    # (no life cycle: the AOB takes the zeros as a real change after gate_accept = 3 gated cycles and flags
    # them stuck after stuck_samples = 10) commands the torque limits and ends in the sensor-fault safe stop
    run, sc = _run(campaign, "zero_0.95s")
    row = run_one(campaign, run)
    assert row["status"] == "ok" and row["safe_stop"] == 0.0 and row["recovered"] == 1.0
    L = Experiment(sc).run().log
    t, ph = L["t"], L["contact_phase"]
    for j in range(ph.shape[1]):
        k = int(np.argmax(t >= 0.95))
        assert ph[k + 1, j] == LOST and ph[-1, j] == LOADED
    ride = sc.replace(contacts=[type(c)(**{**vars(c), "lifecycle": False, "approach_at": 0.0}) for c in sc.contacts])
    L = Experiment(ride).run().log
    assert np.bitwise_or.reduce(L["status"].astype(np.int64)) & int(mc.Status.SAFE_STOP)
    assert np.abs(L["tau"]).max() >= 0.99 * max(campaign.report["tau_limit"])
