"""``multicontact attribute``: one effect off at a time; the exact-model row is the design."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

import multicontact
from multicontact.attribution import VARIANTS, variant_dict

ROOT = Path(__file__).parents[1]
_PKG_PARENT = str(Path(multicontact.__file__).resolve().parents[1])
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (_PKG_PARENT, os.environ.get("PYTHONPATH")) if p),
           MPLBACKEND="Agg")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "multicontact.cli", *args], capture_output=True, text=True,
                          env=ENV, cwd=ROOT, timeout=120)


def _table(text):
    """{variant: {column: cell}} of the markdown table."""
    rows = [ln for ln in text.splitlines() if ln.startswith("| ")]
    head = [c.strip() for c in rows[0].strip("|").split("|")]
    return {cells[0]: dict(zip(head, cells)) for cells in
            ([c.strip() for c in ln.strip("|").split("|")] for ln in rows[1:])}


def test_attribute_table_and_exact_model_settles_in_design_time(tmp_path):
    # 3 s of 4.2 static: the forearm square's edges at 1 s and 2 s
    out = tmp_path / "attr.md"
    r = _cli("attribute", "paper_4_2_static", "--duration", "3", "--out", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    assert out.read_text() == r.stdout
    tab = _table(r.stdout)
    assert set(tab) == {label for label, _ in VARIANTS}
    exact = tab["exact model"]
    for col in ("forearm ts med [s]", "forearm ts max [s]"):
        assert abs(float(exact[col]) - 0.23) <= 0.2 * 0.23, (col, exact[col])
    assert float(exact["forearm OS med [%]"]) < 5.0
    # the friction + noise baseline is slower than designed (the effect the table attributes)
    # (or its steps do not settle at all within the 5 % band limit)
    base = tab["baseline"]["forearm ts med [s]"]
    assert base == "-" or float(base) > 1.2 * 0.23, base
    assert exact["forearm not settled"] == "0 of 2"


def test_variants_are_pure_and_user_errors_exit_2(tmp_path):
    import tomllib
    src = (ROOT / "python/multicontact/scenarios/paper_4_2_static.toml").read_text()
    d = tomllib.loads(src)
    from multicontact.attribution import Skip
    for _, modify in VARIANTS:
        try:
            variant_dict(d, modify)
        except Skip:  # a variant that does not apply (e.g. no compensation to switch off)
            pass
    assert d == tomllib.loads(src)  # the scenario dict is never modified in place
    r = _cli("attribute", str(tmp_path / "missing.toml"), "--duration", "0.1")
    assert r.returncode == 2 and "Traceback" not in r.stderr and "not found" in r.stderr
    r = _cli("attribute", "--duration", "-1")
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_tangential_compensation_row_switches_it_off_or_is_skipped():
    import tomllib
    from multicontact.attribution import Skip, _no_tangential_compensation
    d = tomllib.loads((ROOT / "python/multicontact/scenarios/paper_4_2_moving.toml").read_text())
    labels = [label for label, _ in VARIANTS]
    assert "no tangential friction compensation" in labels
    try:
        _no_tangential_compensation(variant_dict(d, None))
        raise AssertionError("the shipped scenario does not compensate: the row must be skipped")
    except Skip as e:
        assert "tangential_friction" in str(e)
    d["compensation"] = {"tangential_friction": "measured"}
    off = variant_dict(d, _no_tangential_compensation)
    assert off["compensation"]["tangential_friction"] == "off"
    assert d["compensation"]["tangential_friction"] == "measured"


def test_extraction_row_switches_it_and_the_tangential_compensation_off():
    import tomllib
    from multicontact.attribution import Skip, _no_extraction
    from multicontact.scenario import parse_scenario
    path = ROOT / "python/multicontact/scenarios/paper_4_2_moving.toml"
    d = tomllib.loads(path.read_text())
    assert "no friction extraction" in [label for label, _ in VARIANTS]
    with pytest.raises(Skip, match="contact_forces"):
        _no_extraction(variant_dict(d, None))
    wrist = next(n for n, s in d["sensors"].items() if s["type"] == "force_torque")
    d["sensors"][wrist]["contact_forces"] = "extraction"
    d["compensation"] = {"tangential_friction": "measured"}
    off = variant_dict(d, _no_extraction)
    assert off["sensors"][wrist]["contact_forces"] == "projection"
    assert off["compensation"]["tangential_friction"] == "off"
    parse_scenario(off, path)  # a valid scenario (the compensation needs an extracting sensor)


def test_velocity_aid_row_switches_it_off_or_is_skipped():
    import tomllib
    from multicontact.attribution import Skip, _no_velocity_aid
    from multicontact.scenario import parse_scenario
    path = ROOT / "python/multicontact/scenarios/paper_4_2_static.toml"
    d = tomllib.loads(path.read_text())
    assert "no velocity aid" in [label for label, _ in VARIANTS]
    with pytest.raises(Skip, match="observer_velocity_variance"):
        _no_velocity_aid(variant_dict(d, None))
    for c in d["contacts"]:
        c["observer_velocity_variance"] = 1e-6
    off = variant_dict(d, _no_velocity_aid)
    assert all("observer_velocity_variance" not in c for c in off["contacts"])
    assert all(c["observer_velocity_variance"] == 1e-6 for c in d["contacts"])
    parse_scenario(off, path)


def test_velocity_stiffness_row_switches_it_to_the_model_or_is_skipped():
    import tomllib
    from multicontact.attribution import Skip, _no_velocity_aid, _no_velocity_stiffness
    from multicontact.scenario import parse_scenario
    path = ROOT / "python/multicontact/scenarios/paper_4_2_static.toml"
    d = tomllib.loads(path.read_text())
    assert "model stiffness in the velocity aid" in [label for label, _ in VARIANTS]
    with pytest.raises(Skip, match="observer_velocity_stiffness"):
        _no_velocity_stiffness(variant_dict(d, None))
    for c in d["contacts"]:
        c.update(observer_velocity_variance=1e-6, observer_velocity_stiffness="estimated")
    off = variant_dict(d, _no_velocity_stiffness)
    assert all(c["observer_velocity_stiffness"] == "model" for c in off["contacts"])
    assert all(c["observer_velocity_stiffness"] == "estimated" for c in d["contacts"])
    parse_scenario(off, path)
    parse_scenario(variant_dict(d, _no_velocity_aid), path)  # the velocity aid off takes its stiffness with it
