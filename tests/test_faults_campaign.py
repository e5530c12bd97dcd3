"""A campaign of fault cases ([[cases]], campaigns/paper_4_2_static_faults.toml): the cases run on a Dask
LocalCluster give the same rows as in this process; each row has the fault columns
(multicontact.metrics.fault_metrics) and its reference is the same case without its faults; the
report has one row per case; the shipped campaign expresses every fault of issue 10."""
import math

import numpy as np
import pytest

from multicontact.campaign import CampaignError, load_campaign, run_campaign
from multicontact.experiment import Experiment
from multicontact.metrics import fault_metrics, status_names, window_force_error
from multicontact.scenario import SCENARIO_DIR

SCEN = SCENARIO_DIR / "paper_4_2_static.toml"

CASES = f'''
name = "tiny_faults"
scenario = "{SCEN}"
duration = 1.5
seeds = [2]

[set]
"contacts.0.command" = {{ type = "hold", value = 8.0 }}

[report]
tau_limit = [60.0, 60.0, 30.0, 1.0, 20.0, 1.0]

[[cases]]
name = "none"

[[cases]]
name = "table_bias"
faults = [{{ kind = "bias", target = "wrist", value = 2.0, t_start = 0.1, duration = 0.2 }}]

[[cases]]
name = "dropout_stiff"
scale = {{ "objects.table.stiffness" = 2.0 }}
faults = [{{ kind = "dropout", target = "all", t_start = 0.2, duration = 0.05 }}]
'''


def _camp(tmp_path, text=CASES):
    p = tmp_path / "c.toml"
    p.write_text(text)
    return load_campaign(p)


def test_cases_on_dask_and_in_process_agree_with_their_references(tmp_path):
    pytest.importorskip("distributed")
    camp = _camp(tmp_path)
    assert [r["case"] for r in camp.runs()] == ["none", "table_bias", "dropout_stiff"]
    a = run_campaign(camp, tmp_path / "a", workers=0, progress=False, report=False, fmt="csv")
    b = run_campaign(camp, tmp_path / "b", workers=2, progress=False, fmt="csv")
    again = run_campaign(camp, tmp_path / "a", workers=0, progress=False, report=False, fmt="csv")
    assert again["new"] == 0 and again["skipped"] == 3  # resumed: the cases are in the table
    for x, y in zip(a["rows"], b["rows"]):
        for k in ("case", "status", "max_tau", "status_seen", "ok_beyond_limits", "error_after", "error_reference",
                  "paired_after", "recovered", "recovered_unpaired", "excess_after", "recovered_excess"):
            vx, vy = x.get(k), y.get(k)
            assert (vx == vy) or (isinstance(vx, float) and math.isnan(vx) and math.isnan(vy)), (k, vx, vy)
    rows = {r["case"]: r for r in b["rows"]}
    assert all(r["status"] == "ok" for r in rows.values()), [r["message"] for r in rows.values()]
    # the case's own changes: the [set] hold (no force step of the forearm), the scale, the faults
    sc = camp.scenario(camp.runs()[2])
    assert sc.contacts[0].command.type == "hold" and sc.objects["table"].stiffness == 12000.0
    assert [f.kind for f in sc.faults] == ["dropout"]
    # the reference of a case is the same run without its faults
    ref_sc = camp.scenario(camp.runs()[2], faults=False)
    assert ref_sc.faults == [] and ref_sc.objects["table"].stiffness == 12000.0
    ref = Experiment(ref_sc).run().log
    assert rows["dropout_stiff"]["error_reference"] == window_force_error(ref, 0.25 + 1.0)
    none = Experiment(camp.scenario(camp.runs()[0])).run().log
    assert rows["table_bias"]["error_reference"] == window_force_error(none, 0.3 + 1.0)
    assert rows["table_bias"]["fault_end"] == pytest.approx(0.3) and math.isnan(rows["none"]["fault_end"])
    assert rows["none"]["max_tau"] == pytest.approx(np.abs(none["tau"]).max())
    assert "MEASUREMENT_REJECTED" in rows["dropout_stiff"]["status_seen"]  # the controller saw the NaN
    report = (tmp_path / "b" / "report.md").read_text()
    assert "## Cases" in report and all(f"| {c} | 2 | ok |" in report for c in rows)


def test_fault_metrics_on_a_made_up_log():
    class Sc:
        faults = [type("F", (), {"kind": "bias", "t_end": 1.0})()]
    t = np.arange(0, 3.0, 0.002)
    fd = np.full((len(t), 2), 5.0)
    ft = fd + np.where(t[:, None] > 1.5, 0.3, 4.0) * np.array([1.0, -2.0])
    tau = np.zeros((len(t), 2))
    tau[100] = [0.0, 7.0]
    tau[200] = [9.0, 0.0]
    st = np.zeros(len(t))
    st[200] = 1  # a status bit: not counted as OK
    L = {"t": t, "f_desired": fd, "f_true": ft, "tau": tau, "status": st}
    ref = dict(L, f_true=fd + 0.1)
    r = fault_metrics(L, Sc(), tau_limit=[5.0, 5.0], reference=ref)
    assert r["max_tau"] == 9.0 and r["ok_beyond_limits"] == 1 and r["fault_end"] == 1.0
    assert r["error_after"] == pytest.approx(0.6) and r["error_reference"] == pytest.approx(0.1)
    assert r["recovered"] == 1.0 and r["status_seen"] == "|".join(status_names(1)) == "NON_FINITE_STATE"
    assert fault_metrics(L, Sc(), reference=ref, diverged=True)["recovered"] == 0.0
    # paired, per contact: 0.3 - 0.1 and -0.6 - 0.1
    assert r["paired_after"] == pytest.approx(0.7) and r["recovered_unpaired"] == 1.0
    # the worst contacts differ (here contact 1 is 2.5 N off, the reference's contact 0 2.6 N on a command
    # edge): the unpaired errors agree within 0.1 N, the forces differ by 2.6 N per contact
    run = dict(L, f_true=fd + np.where(t[:, None] > 1.5, [0.0, 2.5], 0.0))
    edge = dict(L, f_true=fd + np.where(t[:, None] > 1.5, [2.6, 0.0], 0.0))
    r = fault_metrics(run, Sc(), reference=edge)
    assert r["recovered_unpaired"] == 1.0 and r["paired_after"] == pytest.approx(2.6) and r["recovered"] == 0.0
    # per contact, how much farther from the command than the reference: contact 1 2.5 N against 0 N
    assert r["excess_after"] == pytest.approx(2.5) and r["recovered_excess"] == 0.0
    # contact 0 stuck nearer the command than in the reference (1.3 N off there, 0.2 N here): 1.1 N apart
    near = dict(L, f_true=fd + np.where(t[:, None] > 1.5, [0.2, 0.0], 0.0))
    stuck = dict(L, f_true=fd + np.where(t[:, None] > 1.5, [1.3, 0.0], 0.0))
    r = fault_metrics(near, Sc(), reference=stuck)
    assert r["paired_after"] == pytest.approx(1.1) and r["recovered"] == 0.0
    assert r["excess_after"] == pytest.approx(0.0) and r["recovered_excess"] == 1.0  # contact 0 closer by 1.1 N, 1 as close
    assert fault_metrics(near, Sc(), reference=stuck, diverged=True)["recovered_excess"] == 0.0
    assert math.isnan(fault_metrics(L, Sc())["ok_beyond_limits"])
    assert status_names(1 << 40) == ["bit40"]  # a bit a newer controller adds is still shown


@pytest.mark.parametrize("extra, key, msg", [
    ('\n[parameters.x]\npath = "seed"\nvalues = [1]\n', "cases", "not both"),
    ('\n[[cases]]\nname = "none"\n', "cases[3].name", "duplicate case name"),
    ('\n[[cases]]\nname = "x"\nsmoke = 1\n', "cases[3].smoke", "unknown key"),
    ('\n[[cases]]\nname = "x"\nfaults = [{ kind = "bias", target = "wrist" }]\n', "cases[3]", "needs 'value'"),
])
def test_case_errors_name_the_case(tmp_path, extra, key, msg):
    with pytest.raises(CampaignError, match=msg) as e:
        _camp(tmp_path, CASES + extra)
    assert e.value.key == key


def test_the_shipped_fault_campaign_expresses_issue_10s_faults():
    camp = load_campaign("paper_4_2_static_faults")
    runs = camp.runs()
    assert len(runs) == 36 and len({r["case"] for r in runs}) == 36
    kinds = {}
    for r in runs:
        sc = camp.scenario(r)
        assert sc.duration == 4.0 and sc.contacts[2].command.stop == 1.75  # compressed commands
        for f in sc.faults:
            kinds.setdefault(f.kind, []).append(f)
    amps = sorted((f.target, f.amplitude) for f in kinds["surface_motion"])
    assert amps == [("forearm_object", 0.02), ("table", 0.005), ("table", 0.02), ("table", 0.02), ("table", 0.1)]
    assert sorted(f.distance for f in kinds["start_gap"]) == [0.01, 0.02, 0.05]
    for k in ("frozen", "zero", "dropout"):
        assert len({f.t_start for f in kinds[k]}) == 8
        assert all(f.t_end - f.t_start == pytest.approx(0.2) for f in kinds[k])
    assert sorted((f.value, f.t_start) for f in kinds["spike"]) == [(1000.0, 0.05), (1e160, 2.0)]
    assert camp.scenario([r for r in runs if r["case"] == "stiffer_10x"][0]).objects["table"].stiffness == 60000.0
    assert kinds["torque_limit"][0].limit == camp.report["tau_limit"]
