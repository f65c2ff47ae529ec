"""The linear range (contact.limits): each run's peak fibre stress against the yield
strengths of [limits], on synthetic rows and on a run of the pair basis whose casing moves
freely (no contact), where the stress is the k = 4 pair's, in closed form."""

import json

import numpy as np

from contact.limits import speed_ranges, stress_warnings
from modalrub import driver
from modalrub.cli import main
from modalrub.loading import load_case
from rom import read_interface

YIELDS = {"casing": 345e6, "disk": 550e6}


def _row(omega, casing, disk=1e8, at=90.0, tail=None):
    return {"omega": omega, "max_stress_casing": casing, "max_stress_casing_at": at,
            "max_stress_disk": disk, "max_stress_disk_at": 16.4,
            "tail_stress_casing": None if casing is None else tail or casing / 10,
            "tail_stress_disk": None if disk is None else disk / 10}


def test_speed_ranges_group_neighbours_of_the_sweep():
    speeds = [300, 310, 320, 330, 340, 350]
    assert speed_ranges(speeds, [0, 1, 1, 0, 1, 0]) == "310-320, 340 rad/s"
    assert speed_ranges(speeds, [1] * 6) == "300-350 rad/s"
    assert speed_ranges(speeds, [0] * 6) == ""


def test_the_warning_names_the_speeds_the_peak_where_and_the_tails():
    rows = [_row(300, 2e8), _row(310, 4e8, at=180.0, tail=5e8), _row(320, 9e8, disk=6e8, at=27.0),
            _row(330, 3e8), _row(340, None, disk=None)]
    lines = stress_warnings(rows[:4], YIELDS)
    assert lines == [
        "warning: the casing's peak fibre stress passes its yield strength (345 MPa, "
        "limits.casing_yield_strength) at 2 of 4 speeds (310-320 rad/s), up to 900 MPa at "
        "320 rad/s (the ring node at 27 deg); over the runs' tails at 1 (310 rad/s), up to "
        "500 MPa: a linear elastic model does not describe these runs",
        "warning: the disk's peak fibre stress passes its yield strength (550 MPa, "
        "limits.disk_yield_strength) at 1 of 4 speeds (320 rad/s), up to 600 MPa at 320 "
        "rad/s (the root of the blade at 16 deg); the tails stay below it (up to 60 MPa): a "
        "linear elastic model does not describe the starts (the pulse and the first "
        "contacts)"]
    # a row without stresses (a record written before them): the peaks alone
    assert stress_warnings(rows, YIELDS)[0].endswith(
        "(the ring node at 27 deg): a linear elastic model does not describe these runs")
    # at the yield strength exactly, or without stresses (the 2D model): no warning
    assert stress_warnings([_row(300, 345e6, disk=550e6)], YIELDS) == []
    assert stress_warnings([_row(300, None, disk=None)], YIELDS) == []


FREE = """[rom]
basis = "pair"

[excitation]
pulse_reach = 0.5

[time]
revolutions = 2.0

[study]
speeds = [340.0]
"""


def test_a_free_pair_run_has_the_thin_ring_stress_and_the_limits_rerun_nothing(tmp_path,
                                                                               capsys):
    # the pulse peaks at half the clearance: no contact, the casing rings in its k = 4 pair,
    # sigma = E c (k^2 - 1) v / R^2 at the peak v (docs/model.md 3.5; the 40-element ring's
    # nodal curvature is 3.4% above it, tests/beam/test_stress.py)
    (tmp_path / "case.toml").write_text(FREE)
    assert main(["run", str(tmp_path), "--until", "simulate"]) == 0
    capsys.readouterr()
    assert main(["show", str(tmp_path), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    (row,) = s["sweep"]
    assert row["contact_fraction"] == 0 and row["motion"] == "damped"
    case = load_case(tmp_path)
    c, k = case.casing, case.model.nodal_diameter
    # the pair's own stress per metre of radial displacement: peak over peak (the same nodes
    # sample both, in the same phase), to the sampling: the stresses are evaluated at 5 kHz,
    # the displacement at 20 kHz, and a 140 Hz peak is missed by at most 1 - cos(pi 140 /
    # 5000) = 0.4%
    face = read_interface(case.out / "rom.npz")
    own = np.abs(face.casing.stress[:, 0]).max() / np.abs(face.casing.radial[:, 0]).max()
    measured = row["max_stress_casing"] / row["max_amplitude_casing"]
    assert own * (1 - 4e-3) <= measured <= own * (1 + 1e-9)
    # and the thin ring's, E c (k^2 - 1) / R^2, within the 40 elements' few per cent (the
    # inextensional mode's nodal curvature is 3.4% above it; the beam's pair, 4.7%)
    ring = c.young * (c.thickness / 2) * (k**2 - 1) / c.radius**2  # Pa per m
    assert 1.0 < measured / ring < 1.06
    assert 100e6 < row["max_stress_casing"] < 345e6  # about 5 mm: below the default yield
    assert s["limits"] == {"yield_strength": YIELDS, "warnings": []}
    # a casing alloy that yields at 80 MPa: the same run now warns, and nothing reruns
    (tmp_path / "case.toml").write_text(FREE + "\n[limits]\ncasing_yield_strength = 80e6\n")
    case = load_case(tmp_path)
    assert {st.name: st.state for st in driver.status(case)}["simulate"] == "up to date"
    assert main(["show", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "warning: the casing's peak fibre stress passes its yield strength (80 MPa, " \
        "limits.casing_yield_strength) at 1 of 1 speeds (340 rad/s)" in out
    # the free ring decays (3% damping): its tail stays below 80 MPa, the start does not
    assert row["tail_stress_casing"] < 80e6 < row["max_stress_casing"]
    assert "the tails stay below it" in out
    assert "STALE" not in out


def test_a_map_carries_the_stresses_and_warns_per_combination(tmp_path, capsys):
    import csv
    import io

    from tests.casefiles import CHEAP

    (tmp_path / "case.toml").write_text(CHEAP + '\n[study.grid]\n"contact.friction" = [0.1, '
                                        '0.5]\n\n[limits]\ncasing_yield_strength = 1e6\n')
    assert main(["run", str(tmp_path), "--until", "study", "--jobs", "1"]) == 0
    capsys.readouterr()
    assert main(["show", str(tmp_path), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert all(r["max_stress_casing"] > 1e6 and r["tail_stress_casing"] is not None
               for r in s["map"])
    assert [w.split(":")[1] for w in s["limits"]["map_warnings"]] == [
        " at contact.friction = 0.1", " at contact.friction = 0.5"]
    assert main(["show", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "warning: at contact.friction = 0.5: the casing's peak fibre stress passes its " \
        "yield strength (1 MPa, limits.casing_yield_strength) at 3 of 3 speeds (320-360 " \
        "rad/s)" in out
    assert main(["show", str(tmp_path), "--csv"]) == 0
    table = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert len(table) == 6 and all(float(r["max_stress_casing_pa"]) > 1e6 for r in table)
