"""Scenario files: shipped ones load; bad input gives errors naming file and key."""
from pathlib import Path

import pytest

from multicontact.scenario import ScenarioError, load_scenario, shipped_scenarios

SHIPPED = Path(__file__).parents[1] / "python" / "multicontact" / "scenarios"


def test_shipped_load():
    names = {p.stem for p in shipped_scenarios()}
    assert {"paper_4_1", "paper_4_2_static", "paper_4_2_moving"} <= names
    sc = load_scenario("paper_4_2_moving")
    assert [c.name for c in sc.contacts] == ["forearm", "table", "board"]
    assert sc.tasks[1].command.type == "sinusoid"


def _bad(tmp_path, old, new, name="paper_4_1"):
    text = (SHIPPED / f"{name}.toml").read_text()
    assert old in text
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def test_negative_stiffness(tmp_path):
    p = _bad(tmp_path, "stiffness = 6000.0", "stiffness = -6000.0")
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(p) in str(e.value) and "environment.table.stiffness" in str(e.value) and "> 0" in str(e.value)


def test_unknown_key(tmp_path):
    p = _bad(tmp_path, "seed = 1", "seed = 1\nsed = 2")
    with pytest.raises(ScenarioError, match=r"\[sed\] unknown key"):
        load_scenario(p)


def test_unreadable_file(tmp_path):
    with pytest.raises(ScenarioError, match="file not found"):
        load_scenario(tmp_path / "nope.toml")
    p = tmp_path / "broken.toml"
    p.write_text("name = [")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(p)


def test_unknown_link(tmp_path):
    from multicontact.experiment import Experiment
    p = _bad(tmp_path, 'link = "link6"\nmodel_stiffness', 'link = "link9"\nmodel_stiffness')
    sc = load_scenario(p)
    with pytest.raises(ScenarioError, match=r"contacts\[0\]\.link.*unknown link 'link9'"):
        Experiment(sc, duration=0.01)


def test_bad_command(tmp_path):
    p = _bad(tmp_path, 'type = "sinusoid"', 'type = "sawtooth"')
    with pytest.raises(ScenarioError, match=r"tasks\[1\]\.command\.type"):
        load_scenario(p)


def test_tasks_not_a_list_and_bad_task_command(tmp_path):
    p = _bad(tmp_path, "seed = 1", "seed = 1\ntasks = 5")
    text = p.read_text()
    if "[[tasks]]" in text:  # the file's own [[tasks]] would clash with the key: drop them
        text = text[:text.index("[[tasks]]")]
        p.write_text(text)
    with pytest.raises(ScenarioError, match=r"\[tasks\] must be a list"):
        load_scenario(p)
    text = (SHIPPED / "paper_4_1.toml").read_text()
    assert 'type = "orientation"' in text
    p.write_text(text.replace('type = "orientation"', 'type = "orientation"\ncommand = 7', 1))
    with pytest.raises(ScenarioError, match=r"tasks\[0\]\.command\] must be a table"):
        load_scenario(p)


def test_bad_robot_files(tmp_path):
    from multicontact.experiment import Experiment
    p = _bad(tmp_path, 'robot = "puma560"', 'robot = "x.toml"')
    with pytest.raises(ScenarioError, match=r"\[robot\]"):
        Experiment(load_scenario(p), duration=0.01)
    mj = tmp_path / "arm.xml"  # a valid MJCF without the PUMA's tool, tips and wrist sensor
    bodies = "".join(f'<body name="link{i}" pos="0 0 0.1"><joint name="joint{i}" axis="0 0 1"/>'
                     f'<geom type="capsule" size="0.02" fromto="0 0 0 0 0 0.1" mass="1"/>' for i in range(1, 7))
    mj.write_text(f'<mujoco><worldbody>{bodies}{"</body>" * 6}</worldbody></mujoco>')
    p = _bad(tmp_path, 'robot = "puma560"', f'robot = "{mj}"')
    with pytest.raises(ScenarioError, match=r"\[robot\].*lacks.*tip_table") as e:
        Experiment(load_scenario(p), duration=0.01)
    assert str(p) in str(e.value)
