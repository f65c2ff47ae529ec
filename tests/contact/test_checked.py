"""The a-posteriori check of a cheap basis against a reference (contact/checked.py)."""

import pytest

from contact import read_simulation, read_sweep
from contact.checked import check_sample, checked_sweep
from contact.plan import pulse_amplitude
from rom import reduced_interface
from tests.casefiles import run_settings
from tests.rom.synthetic import casing_modes, disk_modes


def test_the_sample_holds_every_interacting_speed_its_neighbours_and_some_others():
    d, s = "damped", "sustained"
    motions = [d, d, d, s, d, d, d, d, d, d, d, "divergent", d]
    # interacting 3 and 11 with 2, 4, 10, 12; of the others 0, 1, 5, 6, 7, 8, 9 every
    # fourth (0, 7) and the last (9)
    assert check_sample(motions) == [0, 2, 3, 4, 7, 9, 10, 11, 12]
    assert check_sample([d] * 5, stride=2) == [0, 2, 4]
    assert check_sample([s] * 3) == [0, 1, 2]


@pytest.fixture(scope="module")
def face():
    return reduced_interface(disk_modes(), casing_modes())


def _settings(reach):
    # the synthetic pair at mu = 0.5: at 335 rad/s damped for a kick of 2 clearances,
    # interacting from 3.75 (tests/contact/test_sweep.py's ladder)
    return run_settings(clearance=0.01, friction=0.5, revolutions=20.0, output_rate=5000.0,
                        pulse_reach=reach)


def test_no_escalation_where_the_cheap_model_agrees(tmp_path, face):
    speeds = [325.0, 335.0, 345.0]
    sweep = checked_sweep(face, face, _settings(2.0), _settings(2.0), speeds,
                          directory=tmp_path, names=("cheap", "reference"), stride=2)
    v = sweep.info["verdicts"]
    assert not v["escalated"] and v["disagreed"] == 0 and v["checked"] == 2  # 325 and 345
    assert [e["model"] for e in v["per_speed"]] == ["reference", "cheap", "reference"]
    assert [e["checked_by"] for e in v["per_speed"]] == ["reference", None, "reference"]
    assert sweep.motion == ("damped",) * 3
    assert not (tmp_path / "reference").exists()
    assert read_sweep(tmp_path).info["verdicts"] == v


def test_escalation_where_the_cheap_model_misses_a_rub(tmp_path, face):
    # a "reference" kicked harder (4 clearances) rubs at 335 rad/s where the cheap run (2)
    # does not: the checked speed disagrees, and every speed is rerun with the reference
    speeds = [325.0, 330.0, 335.0, 340.0, 345.0]
    sweep = checked_sweep(face, face, _settings(2.0), _settings(4.0), speeds,
                          directory=tmp_path, names=("cheap", "reference"), stride=2)
    v = sweep.info["verdicts"]
    assert v["escalated"] and v["disagreed"] >= 1 and v["checked"] == 3  # 325, 335, 345
    assert all(e["model"] == "reference" for e in v["per_speed"])
    assert [e["agree"] for e in v["per_speed"]][2] is False
    assert v["per_speed"][2]["cheap"] == "damped" and sweep.motion[2] != "damped"
    for i, w in enumerate(speeds):  # each file is the reference's run at its speed
        r = read_simulation(tmp_path / sweep.files[i])
        assert r.omega == w and r.motion == sweep.motion[i]
        assert r.stats["pulse_amplitude"] == pytest.approx(pulse_amplitude(face,
                                                                           _settings(4.0)))
    # tolerance: one disagreement allowed, no escalation, the checked verdicts are the
    # reference's and the others the cheap model's
    relaxed = checked_sweep(face, face, _settings(2.0), _settings(4.0), speeds,
                            directory=tmp_path / "relaxed", names=("cheap", "reference"),
                            stride=2, tolerance=v["disagreed"])
    w = relaxed.info["verdicts"]
    assert not w["escalated"]
    assert [e["model"] for e in w["per_speed"]] == ["reference", "cheap", "reference", "cheap",
                                                    "reference"]


def test_the_direct_route_is_the_reference_at_every_speed(tmp_path, face):
    # direct_sweep: the reference's run_sweep, recorded as checked_sweep records its verdicts;
    # the same speeds as the escalated sweep above give its motions (every one the
    # reference's there too)
    from contact.checked import direct_sweep
    from contact.sweep import run_sweep

    speeds = [325.0, 335.0, 345.0]
    sweep = direct_sweep(face, _settings(4.0), speeds, directory=tmp_path / "direct",
                         names=("cheap", "reference"), note={"step_ratio": 2.0})
    plain = run_sweep(face, _settings(4.0), speeds, directory=tmp_path / "plain")
    assert sweep.motion == plain.motion and "damped" != sweep.motion[1]
    v = sweep.info["verdicts"]
    assert v["route"] == "direct" and v["checked"] == 0 and v["step_ratio"] == 2.0
    assert [e["model"] for e in v["per_speed"]] == ["reference"] * 3
    assert [e["omega"] for e in v["per_speed"]] == speeds
    assert read_sweep(tmp_path / "direct").info["verdicts"] == v


def test_verdict_source_says_each_route():
    from contact.results import verdict_source

    direct = {"route": "direct", "cheap": "craig-bampton", "reference": "full order (817 "
              "modes)", "checked": 0, "disagreed": 0, "tolerance": None, "escalated": False,
              "step_ratio": 2.31, "direct_ratio": 3.0}
    assert verdict_source(direct, 21) == (
        "the full order (817 modes) at every speed, rom.basis = \"auto\" having found that "
        "checking craig-bampton would cost about as much (the full order needs 2.31 times its "
        "steps, at most rom.auto_direct_ratio = 3)")
    checked = dict(direct, route="checked", checked=9, disagreed=1, tolerance=0,
                   escalated=True, step_ratio=4.0)
    text = verdict_source(checked, 21)
    assert text.startswith("craig-bampton, checked against the full order (817 modes) at 9 "
                           "of 21 speeds (the full order needs 4 times its steps, more than")
    assert text.endswith("every verdict is the full order's)")
    # a record written before the route and the ratio: the check, without the why
    old = {k: v for k, v in checked.items() if k not in ("route", "step_ratio",
                                                         "direct_ratio")}
    assert verdict_source(old, 21).startswith("craig-bampton, checked against the full order "
                                              "(817 modes) at 9 of 21 speeds: 1 disagreed")
    assert verdict_source({"route": "unchecked", "cheap": "pair", "reason": "why"}, 3) == \
        "pair alone, unchecked: why"
