"""The fault campaign with issue 10's protections on (campaigns/paper_4_2_static_faults.toml's [set]: the
controller's torque limits = the report's tau_limit, every contact under its life cycle): four of its
cases in this process, against the goals of issue 10.

* the retracting table (20 mm for 0.3 s): declared lost within 2 servo periods (4 ms, the goal) of the
  true force falling (the fast loss test; without it 3 periods), held, approached again, made again
  by the returning table, with no false loss in its push or the unloading after it; the force 1 s after the fault ends within 1 N of the
  case without the fault (paired, per contact);
* the same with the plant's torque clipped at 1.2x the fault-free peaks: the same outcome;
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
    # the fast loss test (the reading fell below half its 5-period low-pass): 1 period after the true force
    # fell; the slow level alone (loss_fraction 0.1 x 5 N = 0.5 N, within the noise of the mean of two
    # readings, sigma 0.55 N) took 3
    assert loss[0]["t"] <= 2.0 + 0.01 and loss[0]["delay_periods"] <= 2 and loss[-1]["remade"]
    # lost once: the returning table pushes the tip away at > loss_speed with 36 N (no loss: the force is
    # above the command; the speed test alone declared it lost) and the unloading from that push is no
    # fast loss (the reading falls slower than its 5-period low-pass follows)
    assert len(loss) == 1
    assert row["paired_after"] <= 1.0
    sc.contacts[1].fast_loss_fraction = 0.0  # the slow level alone
    slow = [x for x in compute_metrics(Experiment(sc).run().log)["lifecycle"]["table"]["losses"] if x["t"] >= 2.0]
    assert slow[0]["delay_periods"] >= loss[0]["delay_periods"] + 1


def test_without_the_protections_the_retracting_table_commands_huge_torques(campaign):
    import copy
    c = copy.deepcopy(campaign)
    for k in ("robot.torque_limits", "contacts.*.lifecycle", "contacts.*.approach_speed", "contacts.*.approach_gain",
              "contacts.*.loss_fraction", "contacts.*.approach_timeout"):
        c.base.pop(k)
    run, sc = _run(c, "table_retracts_20mm")
    assert sc.robot.torque_limits == "model" and not any(x.lifecycle for x in sc.contacts)  # the PUMA file: none
    row = run_one(c, run)
    assert row["max_tau"] > 3 * max(campaign.report["tau_limit"]) and row["ok_beyond_limits"] > 0  # 213 N m, 89 cycles
    assert row["recovered"] == 0.0
    assert "CONTACT_LOST" not in row["status_seen"]
