"""The linear range (contact.limits): each run's peak stress against the yield strengths
and its peak rotation against the small-rotation limit of [limits], on synthetic rows and on
a run of the pair basis whose casing moves freely (no contact), where the stress and the
rotation are the k = 4 pair's, in closed form."""

import json

import numpy as np
import pytest

from contact.limits import linear_range_warnings, rotation_warnings, speed_ranges, stress_warnings
from modalrub import driver
from modalrub.cli import main
from modalrub.loading import load_case
from rom import read_interface

YIELDS = {"casing": 345e6, "disk": 550e6}


def _row(omega, casing, disk=1e8, at=90.0, tail=None):
    return {"omega": omega, "max_stress_casing": casing, "max_stress_casing_at": at,
            "max_stress_disk": disk, "max_stress_disk_at": 16.4,
            "max_stress_disk_radius": 0.2795,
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
        "warning: the casing's peak stress passes its yield strength (345 MPa, "
        "limits.casing_yield_strength) at 2 of 4 speeds (310-320 rad/s), up to 900 MPa at "
        "320 rad/s (at 27 deg, fixed frame); over the runs' tails at 1 (310 rad/s), up to "
        "500 MPa: a linear elastic model does not describe these runs",
        "warning: the disk's peak stress passes its yield strength (550 MPa, "
        "limits.disk_yield_strength) at 1 of 4 speeds (320 rad/s), up to 600 MPa at 320 "
        "rad/s (at 16 deg, r = 280 mm, rotating frame); the tails stay below it (up to 60 MPa): a "
        "linear elastic model does not describe the starts (the pulse and the first "
        "contacts)"]
    # a row without stresses (a record written before them): the peaks alone
    assert stress_warnings(rows, YIELDS)[0].endswith(
        "(at 27 deg, fixed frame): a linear elastic model does not describe these runs")
    # at the yield strength exactly, or without stresses (the 2D model): no warning
    assert stress_warnings([_row(300, 345e6, disk=550e6)], YIELDS) == []
    assert stress_warnings([_row(300, None, disk=None)], YIELDS) == []


def test_the_rotation_warning_fires_past_the_limit_and_not_at_or_below_it():
    def row(omega, casing, tail, disk=0.01):
        return {"omega": omega, "max_rotation_casing": casing, "max_rotation_casing_at": 45.0,
                "tail_rotation_casing": tail, "max_rotation_disk": disk,
                "max_rotation_disk_at": 0.0, "tail_rotation_disk": disk}

    rows = [row(300, 0.05, 0.02), row(310, 0.25, 0.2), row(320, 0.1, 0.1)]
    assert rotation_warnings(rows, 0.1) == [
        "warning: the casing's peak rotation passes the small-rotation limit (0.1 rad = 5.73 "
        "deg, limits.max_rotation) at 1 of 3 speeds (310 rad/s), up to 0.25 rad = 14.3 deg "
        "at 310 rad/s (at 45 deg, fixed frame); over the runs' tails at 1 (310 rad/s), up to "
        "0.2 rad = 11.5 deg: linear kinematics does not describe these runs"]
    assert rotation_warnings(rows, 0.25) == []  # at the limit exactly: inside it
    assert rotation_warnings([row(300, None, None, None)], 1e-9) == []  # not recorded
    # both measures, stress first
    both = linear_range_warnings([_row(300, 4e8) | row(300, 0.3, 0.01)], YIELDS, 0.1)
    assert [line.split(" passes ")[0] for line in both] == [
        "warning: the casing's peak stress", "warning: the casing's peak rotation"]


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
    assert s["limits"] == {"yield_strength": YIELDS, "max_rotation": 0.1, "warnings": []}
    # the rotation: the pair's own per metre of radial displacement, and the inextensional
    # ring's, psi = (1/R)(u - dv/dtheta) = (k - 1/k) (A/R) sin k theta for v = A cos k
    # theta, u = -(A/k) sin k theta (the section's rotation; beam.structures), at the ring
    # nodes (the pulse rings the cos mode, which peaks at node 0; its rotation, a quarter
    # wave on, peaks between nodes: sin 72 deg of it at 40 nodes and k = 4)
    own = np.abs(face.casing.rotation[:, 0]).max() / np.abs(face.casing.radial[:, 0]).max()
    measured = row["max_rotation_casing"] / row["max_amplitude_casing"]
    assert own * (1 - 4e-3) <= measured <= own * (1 + 1e-9)
    nodes = np.abs(np.sin(k * face.casing.angles)).max()
    assert measured == pytest.approx(nodes * (k - 1 / k) / c.radius, rel=0.02)
    assert row["tail_rotation_casing"] < row["max_rotation_casing"] < 0.1
    # a casing alloy that yields at 80 MPa: the same run now warns, and nothing reruns
    (tmp_path / "case.toml").write_text(FREE + "\n[limits]\ncasing_yield_strength = 80e6\n")
    case = load_case(tmp_path)
    assert {st.name: st.state for st in driver.status(case)}["simulate"] == "up to date"
    assert main(["show", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "warning: the casing's peak stress passes its yield strength (80 MPa, " \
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
    assert "warning: at contact.friction = 0.5: the casing's peak stress passes its " \
        "yield strength (1 MPa, limits.casing_yield_strength) at 3 of 3 speeds (320-360 " \
        "rad/s)" in out
    assert main(["show", str(tmp_path), "--map-csv"]) == 0
    table = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert len(table) == 6 and all(float(r["max_stress_casing_pa"]) > 1e6 for r in table)
    # the speed in critical units and the envelope's growth rate, per run
    assert all(float(r["omega_ratio"]) == pytest.approx(
        float(r["omega_rad_s"]) / float(r["critical_speed_analytic_rad_s"])) and
        r["growth_rate_1_s"] != "" for r in table)
