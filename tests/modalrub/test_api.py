"""modalrub from Python (modalrub.api): a derived case written out and read back, checked as
the command line checks it, run through the driver, and its results refused when stale."""

import pytest

import modalrub
from modalrub.loading import case_text, load_case, parse_case
from modalrub.schema import Case as Spec
from tests.casefiles import CHEAP

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(p.name for p in (ROOT / "cases").iterdir()
                                        if (p / "case.toml").is_file()))
def test_case_text_reads_back_to_the_same_case(name, tmp_path):
    # every shipped case, written out by case_text and parsed again: the same case, every
    # float to the last digit
    case = load_case(ROOT / "cases" / name)
    assert parse_case(case_text(case), case.path) == case


def test_case_text_writes_only_what_differs_from_the_defaults(tmp_path):
    case = parse_case("[contact]\nfriction = 0.30000000000000004\n", tmp_path / "case.toml")
    text = case_text(case, header="a note")
    assert text == "# a note\n\n[contact]\nfriction = 0.30000000000000004\n"
    assert case_text(parse_case("", tmp_path / "case.toml")) == "\n"


def test_with_values_writes_a_checked_case_of_its_own(tmp_path):
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "case.toml").write_text(CHEAP)
    base = modalrub.Case.load(tmp_path / "base")
    derived = base.with_values({"contact.friction": 0.5, "study.speeds": [330.0]},
                               tmp_path / "derived", grid={"contact.method": ["lcp",
                                                                              "lagrange"]})
    assert derived.value("contact.friction") == 0.5 and base.value("contact.friction") != 0.5
    again = load_case(tmp_path / "derived")  # the file on disk is the same case
    assert again == derived.spec and again.grid == {"contact.method": ("lcp", "lagrange")}
    assert "derived from" in (tmp_path / "derived" / "case.toml").read_text()
    # every other key as the base has it
    assert again.replace(path=base.spec.path, contact=base.spec.contact,
                         study=base.spec.study) == base.spec
    # bad input: one line naming the key, nothing written
    with pytest.raises(modalrub.InputError, match=r"contact\.frictoin: unknown key.*"
                                                  r"contact\.friction"):
        base.with_values({"contact.frictoin": 0.5}, tmp_path / "bad")
    with pytest.raises(modalrub.InputError, match=r"contact\.friction: expected a number"):
        base.with_values({"contact.friction": "high"}, tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
    with pytest.raises(modalrub.InputError, match="a directory of its own"):
        base.with_values({"contact.friction": 0.5}, tmp_path / "base")
    # a different case already in the directory is kept unless overwrite=True
    with pytest.raises(modalrub.InputError, match="a different case is already there"):
        base.with_values({"contact.friction": 0.2}, tmp_path / "derived")
    assert load_case(tmp_path / "derived") == derived.spec
    base.with_values({"contact.friction": 0.2}, tmp_path / "derived", overwrite=True)
    assert load_case(tmp_path / "derived").contact.friction == 0.2


def test_run_then_results_and_stale_results_refused(tmp_path):
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "case.toml").write_text(CHEAP)
    case = modalrub.Case.load(tmp_path / "base")
    with pytest.raises(modalrub.StaleResults, match="simulate missing"):
        case.results()
    case.run(until="simulate")
    res = case.results()
    assert [r.omega for r in res.rows] == sorted(case.spec.speeds())
    assert res.summary["sweep"][0]["motion"] == res.rows[0].motion
    assert res.sweep is not None and res.map is None
    assert case.status()["simulate"] == "up to date"
    # the case changes on disk: its results are a rerun's to replace, not to hand back
    changed = case.with_values({"contact.friction": 0.25}, tmp_path / "other")
    stale = modalrub.Case(changed.spec.replace(path=case.spec.path))
    with pytest.raises(modalrub.StaleResults, match=r"simulate stale \(case changed"):
        stale.results()
    assert stale.results(allow_stale=True).rows == res.rows
    assert isinstance(case.spec, Spec)


def test_a_script_without_a_main_guard_runs_once_with_workers(tmp_path):
    # multiprocessing runs a script's top level again in every worker it starts; the
    # engines start theirs without it (contact.engine._main_not_rerun), so a script that
    # calls run(jobs=2) unguarded runs once, with the local pool and with Dask's
    import subprocess
    import sys

    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "case.toml").write_text(CHEAP)
    script = tmp_path / "script.py"
    script.write_text(
        "import modalrub\n"
        "print('top level', flush=True)\n"
        "case = modalrub.Case.load('base')\n"
        "case.run(until='simulate', jobs=2)\n"
        "study = case.with_values({}, 'study', grid={'contact.friction': [0.0, 0.5]})\n"
        "study.run(until='study', jobs=2)\n"
        "print(len(case.results().rows), len(study.results().map), flush=True)\n")
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines.count("top level") == 1
    assert lines[-1] == "3 6"


def test_a_sweep_and_a_map_given_in_rpm_run_in_rad_per_second(tmp_path):
    # study.speed_unit = "rpm": 3150 and 3250 rpm are 105 pi and 325 pi / 3 rad/s, in the
    # sweep's rows and in the map's (the study scales its speeds as the sweep does)
    import math

    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "case.toml").write_text(CHEAP)
    base = modalrub.Case.load(tmp_path / "base")
    rpm = base.with_values({"study.speed_unit": "rpm", "study.speeds": [3150, 3250]},
                           tmp_path / "rpm", grid={"contact.friction": [0.0, 0.5]})
    rpm.run(until="study")
    res = rpm.results()
    expect = [3150 * math.pi / 30, 3250 * math.pi / 30]
    assert [r.omega for r in res.rows] == pytest.approx(expect, rel=1e-14)
    assert sorted({r["omega"] for r in res.map}) == pytest.approx(expect, rel=1e-14)
    assert all(r["omega_ratio"] == pytest.approx(r["omega"] / r["critical_speed_analytic"])
               for r in res.map)
