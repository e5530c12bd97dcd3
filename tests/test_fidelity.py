"""multicontact fidelity: the paper's experiments with each remedy of the Fidelity issue, against its
goals. On 4.2 static the identified joint friction compensation removes most of the steady-state
error the PUMA's Coulomb friction leaves (1.06 N -> 0.25 N, README "Fidelity") and settles more steps
to the command."""
import math

from multicontact.fidelity import VARIANTS, _tangential, fidelity, goals_met, markdown


def test_friction_compensation_removes_the_steady_state_error():
    res = fidelity(experiments=("paper_4_2_static",), variants=VARIANTS[:2])
    paper, comp = res["rows"]
    assert paper["status"] == comp["status"] == "ok"
    assert paper["steps"] == comp["steps"] == 12
    assert paper["ss_error"] > 0.8
    assert comp["ss_error"] < 0.4 * paper["ss_error"]
    assert comp["settled"] >= paper["settled"] + 3
    text = markdown(res)
    assert text.count("| paper_4_2_static |") == 2


def test_goals_are_judged_as_the_issue_states():
    ok = {"steps": 12, "settled": 11, "median": 0.29, "ss_error": 0.2, "coupling": 0.9, "rms_moving": math.nan}
    assert goals_met("paper_4_2_static", ok) == []
    bad = dict(ok, settled=10, median=0.31)
    assert len(goals_met("paper_4_2_static", bad)) == 2
    assert goals_met("paper_4_1", {"steps": 8, "settled": 7, "median": 0.3, "ss_error": 0.0, "coupling": 0.0,
                                   "rms_moving": 0.9})[0].startswith("RMS while moving")


def test_tangential_compensation_variant_steadies_the_null_space_motion():
    """4.1's wrist-x sinusoid slides both tips over a 0.3 friction surface: compensating the extracted
    tangential force (J_p^T f_t) cuts the wrist-x task's tracking error while it moves (the null-space
    dynamics the friction disturbs; README "Fidelity")."""
    labels = [v[0] for v in VARIANTS]
    ext, tan = (VARIANTS[labels.index(k)] for k in ("+ friction extraction",
                                                    "extraction + tangential friction compensation"))
    assert set(tan[1]) - set(ext[1]) == {_tangential}  # the same run with the compensation added
    res = fidelity(experiments=("paper_4_1",), variants=[ext, tan])
    ext, tan = res["rows"]
    assert ext["status"] == tan["status"] == "ok"
    assert tan["task_rms"] < 0.5 * ext["task_rms"], (ext["task_rms"], tan["task_rms"])
    assert "point task RMS [mm]" in markdown(res)
