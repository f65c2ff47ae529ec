"""Sweeps in parallel, their files and the reading API; the paper case end to end."""

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from contact import read_simulation, read_sweep
from contact.limits import LIMIT_FIELDS
from contact.plan import pulse_amplitude, time_step
from contact.sweep import run_speed, run_sweep
from modalrub.loading import load_case
from rom import reduced_interface
from tests.casefiles import run_settings
from tests.rom.synthetic import casing_modes, disk_modes

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def face():
    return reduced_interface(disk_modes(), casing_modes())


def test_derived_step_and_pulse(face):
    s = run_settings(clearance=0.01, friction=0.1, safety=0.5, steps_per_passage=50)
    speed = 300.0
    # h = min(safety 2 / omega_max, 2 pi / (N Omega) / steps_per_passage)
    expected = min(0.5 * 2 / face.omega_max, 2 * np.pi / (22 * speed) / 50)
    assert time_step(face, s, speed) == pytest.approx(expected)
    # the derived pulse drives the free casing to pulse_reach * clearance: check by the
    # closed-form response of an undamped oscillator to a rectangular pulse
    f = pulse_amplitude(face, s)
    w, tau = face.casing.omega[0], s.pulse_duration
    assert 0.47 * 2 * f / w**2 * abs(np.sin(w * tau / 2)) == pytest.approx(2 * 0.01)


def test_parallel_sweep_files_and_reader(tmp_path, face):
    s = run_settings(clearance=0.01, friction=0.3, method="lcp", revolutions=3.0,
                    output_rate=5000.0)
    speeds = [250.0, 300.0, 350.0]
    sweep = run_sweep(face, s, speeds, directory=tmp_path, jobs=2)
    back = read_sweep(tmp_path)
    assert back.files == ("speed-000.npz", "speed-001.npz", "speed-002.npz")
    np.testing.assert_array_equal(back.omega, speeds)
    assert back.motion == sweep.motion
    for i, w in enumerate(speeds):
        r = back.simulation(i)
        assert r.omega == w and r.q.shape[1] == 4 and r.gap.shape[1] == 22
        assert r.time[-1] == pytest.approx(3 * 2 * np.pi / w, rel=1e-3)
        assert np.all(np.isfinite(r.gap)) and r.normal_force.min() >= 0
        np.testing.assert_array_equal(r.tangential_force, 0.3 * r.normal_force)
        assert r.stats["max_penetration"] < 1e-9 * 0.01  # lcp: exact for the ROM
    with pytest.raises(ValueError, match="not a readable"):
        read_simulation(tmp_path / "missing.npz")


@pytest.mark.slow
def test_paper_case_end_to_end(tmp_path):
    case_dir = tmp_path / "paper-n22-k4"
    case_dir.mkdir()
    shutil.copy(ROOT / "cases" / "paper-n22-k4" / "case.toml", case_dir / "case.toml")
    case = load_case(case_dir)
    # the cheap basis of rom.basis = "auto" (whose verdicts on the beam model are the full
    # order's: tests/modalrub/test_cli.py), integrated alone
    case = case.replace(study=dataclasses.replace(case.study, speeds=(300.0, 345.0)),
                        time=dataclasses.replace(case.time, revolutions=10.0),
                        rom=dataclasses.replace(case.rom, basis="craig-bampton"))
    from modalrub.stages import modes, rom, simulate
    modes.run(case)
    # Craig-Bampton without fixed-interface modes: the whole flexible
    # ring (40 nodes x 4 dof less its 3 rigid-body motions) and one static constraint mode
    # per blade-tip dof (radial and tangential: 2 N)
    basis = rom.run(case)["basis"]
    assert (basis["name"], basis["casing_modes"], basis["disk_modes"]) == \
        ("craig-bampton", 40 * 4 - 3, 2 * 22)
    from rom import read_interface
    face = read_interface(case.out / "rom.npz")
    assert face.k == 4 and face.n_blades == 22 and face.model == "beam"
    assert face.info["casing.oriented_by"] == "radial"
    out = simulate.run(case, jobs=1)
    assert sorted(out) == ["coincidences", "critical_speed_numerical", "run_settings", "sweep",
                           "verdicts", "warnings"]
    # the k = 4 pair's own coincidence, Omega_ct, is among those listed around 300-345 rad/s
    assert any(c["casing_nd"] == c["disk_nd"] == 4 and c["kind"] == "(wc + wd)/h" and
               c["disk_family"] == 1 and abs(c["speed"] - 343.6) < 1.0
               for c in out["coincidences"])
    # its verdicts said to be its own, unchecked, in summary.json and in sweep.npz (the
    # report's)
    assert out["verdicts"]["route"] == "unchecked" and "not checked" in \
        out["verdicts"]["reason"]
    assert read_sweep(case.out).info["verdicts"] == out["verdicts"]
    assert out["run_settings"]["friction"] == case.contact.friction == 0.1
    assert out["warnings"] == []  # the default basis, lagrange, mu = 0.1 (docs/atlas.md)
    json.dumps(out)
    assert [row["omega"] for row in out["sweep"]] == [300.0, 345.0]
    for row in out["sweep"]:
        assert set(row) == {"omega", "omega_ratio", "growth_rate", "motion",
                            "max_amplitude_casing", "max_amplitude_disk",
                            "contact_fraction", "tail_amplitude", "confidence", "reason",
                            "solver_failures", "revolutions", "gap_harmonic", "gap_pattern",
                            "force_pattern", *LIMIT_FIELDS, "energy_pattern",
                            "family_pattern", "tail_energy_nd"}
        # the speed in critical units: Omega / Omega_ct of the k pairs, (omega_c + omega_bd) / k
        # (docs/model.md 1), 343.6 rad/s
        ct = (face.pair_omega.sum()) / face.k
        assert row["omega_ratio"] == pytest.approx(row["omega"] / ct, rel=1e-12)
        # the tail's modal energy by structure and nodal diameter: the pattern names the
        # leading groups ("casing ND 2 (61%), ..."), each a share of the table's total
        casing, disk = row["tail_energy_nd"]
        total = sum(casing) + sum(disk)
        assert total > 0 and min(casing + disk) >= 0
        first = row["energy_pattern"].split(", ")[0]
        part, _, nd, share = first.replace("(", "").replace("%)", "").split()
        table = casing if part == "casing" else disk
        assert int(share) == round(100 * table[int(nd)] / total)
        assert table[int(nd)] == max(casing + disk)
        # the beam model's stresses: where on the ring (a node's angle) and on which root
        assert row["max_stress_casing"] > 0 and row["max_stress_disk"] > 0
        assert 0 < row["tail_stress_casing"] <= row["max_stress_casing"]
        assert 0 < row["tail_stress_disk"] <= row["max_stress_disk"]
        assert row["max_stress_casing_at"] in {9.0 * i for i in range(40)}
        assert any(abs(row["max_stress_disk_at"] - 360.0 * j / 22) < 1e-9 for j in range(22))
        assert 0 < row["tail_rotation_casing"] <= row["max_rotation_casing"]
        assert 0 < row["tail_rotation_disk"] <= row["max_rotation_disk"]
        assert row["max_stress_casing_radius"] == case.casing.radius
        # a rubbing pattern where the tail has contact, none where it does not
        assert bool(row["gap_pattern"]) == (row["motion"] != "damped")
        assert row["solver_failures"] == 0
        # judged at 5 and 10 revolutions; run on (to 20 at most) only if the class changed
        assert 10.0 - 1e-6 <= row["revolutions"] <= 20.0 + 1e-6
        # the derived pulse drives the casing past the clearance: contact happens
        assert row["max_amplitude_casing"] > case.contact.clearance
        assert 0 < row["contact_fraction"] <= 1
    for path in simulate.outputs(case):
        assert path.exists()
    crit = out["critical_speed_numerical"]
    motions = [row["motion"] for row in out["sweep"]]
    assert crit == next((r["omega"] for r in out["sweep"] if r["motion"] != "damped"), None)
    assert read_sweep(case.out).motion == tuple(motions)


@pytest.mark.slow
def test_beam_full_reference_matches_the_rom_before_contact(tmp_path):
    # the pulse loads only the casing pair, so until the first contact the full-order
    # reference (all modes) and the ROM follow the same free damped casing wave
    case_dir = tmp_path / "full"
    case_dir.mkdir()
    text = (ROOT / "cases" / "paper-n22-k4" / "case.toml").read_text()
    (case_dir / "case.toml").write_text(text.replace('type = "beam"', 'type = "beam-full"'))
    case = load_case(case_dir)
    assert case.model.type == "beam-full"
    case = case.replace(study=dataclasses.replace(case.study, speeds=(343.0,)),
                        time=dataclasses.replace(case.time, duration=3e-3,
                                                 output_rate=2e5))
    from modalrub.stages import modes, rom, simulate
    modes.run(case)
    rom.run(case)
    out = simulate.run(case)
    assert out["sweep"][0]["omega"] == 343.0
    full = read_sweep(case.out).simulation(0)
    assert full.model == "beam-full" and full.stats["stability_limit"] < 1e-5
    first = np.flatnonzero(full.normal_force.max(axis=1) > 0)
    assert first.size  # the derived pulse does reach the casing within 3 ms
    before = slice(0, first[0] - 1)
    from contact.sweep import run_speed
    from rom import read_interface, read_modes, reduced_interface
    assert read_interface(case.out / "rom.npz").n_modes == 817  # every mode but the rigid
    face = reduced_interface(*(read_modes(p) for p in modes.outputs(case)))
    r = run_speed(face, simulate.settings(case), 343.0, step=full.step)
    np.testing.assert_allclose(r.q[before], full.q[before], atol=1e-9 * np.abs(r.q).max())


def _settings_for(revolutions, max_extension):
    return run_settings(clearance=0.01, friction=0.1, revolutions=revolutions,
                        max_extension=max_extension, output_rate=5000.0)


def test_a_decaying_run_stops_at_its_length(face):
    # clearance 1 m: nothing touches, damped at half the length and at the length (the
    # class settled): the run is not extended, though it may go on to 3 times that
    s = _settings_for(4.0, 3.0)  # the pulse of a 0.01 m clearance
    s = dataclasses.replace(s, clearance=1.0, pulse_amplitude=pulse_amplitude(face, s))
    r = run_speed(face, s, 300.0)
    assert r.motion == "damped" and r.stats["judgements"] == 2
    assert r.stats["revolutions"] == pytest.approx(4.0, abs=1e-3)
    assert r.time[-1] == pytest.approx(4.0 * 2 * np.pi / 300.0, rel=1e-9)  # its last output


def test_a_changing_class_extends_the_run_until_it_settles(face, monkeypatch):
    # the rule of contact.sweep.settle on a class that changes as the run goes on: sustained
    # up to 6 revolutions, divergent after (a slow growth, as measured in the full order at
    # 335 rad/s: sustained at 50 revolutions, divergent at 100)
    import contact.sweep as sweep_mod

    speed = 300.0
    real = sweep_mod._judged

    def judged(face_, run, w):
        revs = run.time[-1] * w / (2 * np.pi)
        c = real(face_, run, w)
        return dataclasses.replace(c, motion="sustained" if revs < 6 - 1e-9 else "divergent")

    monkeypatch.setattr(sweep_mod, "_judged", judged)
    # judged at 2 and 4 (sustained: settled), a fixed length changes nothing
    r = run_speed(face, _settings_for(4.0, 3.0), speed)
    assert r.motion == "sustained" and r.stats["revolutions"] == pytest.approx(4, abs=1e-3)
    # length 8: judged sustained at 4, divergent at 8, then (half a length on) divergent at
    # 12: settled
    r = run_speed(face, _settings_for(8.0, 3.0), speed)
    assert r.motion == "divergent" and r.stats["judgements"] == 3
    assert r.stats["revolutions"] == pytest.approx(12, abs=1e-2)
    assert r.stats["confidence_reason"].find("not settled") < 0
    # a class that flips at every judgement never settles: the run stops at its cap (3 times
    # 4 revolutions), and says so
    flips = iter(["damped", "sustained"] * 10)
    monkeypatch.setattr(sweep_mod, "_judged", lambda face_, run, w: dataclasses.replace(
        real(face_, run, w), motion=next(flips)))
    r = run_speed(face, _settings_for(4.0, 3.0), speed)
    assert r.stats["revolutions"] == pytest.approx(12, abs=1e-2)
    assert r.stats["judgements"] == 6  # at 2, 4, 6, 8, 10 and 12 revolutions
    assert r.stats["confidence"] == "low" and "not settled" in r.stats["confidence_reason"]


def test_the_kick_threshold_is_the_bisection_done_by_hand(face):
    # by hand: the synthetic pair at 335 rad/s, mu = 0.5, 20 revolutions, a run per kick
    # (run_speed's class), bisected from 1 to 4 clearances down to 0.125; kick_threshold must
    # give the same bracket, each end verified by its own run. (A ladder of kicks is not the
    # check: near the threshold the rub can start, stop and start again with the kick, and
    # which crossing lies between two kicks moves with the round-off of the compiled loop.)
    from contact.sweep import KickSearch, kick_threshold

    speed = 330.0 + 5.0
    s = run_settings(clearance=0.01, friction=0.5, revolutions=20.0, output_rate=5000.0)

    def rubs(reach):
        return run_speed(face, dataclasses.replace(s, pulse_reach=reach), speed).motion != \
            "damped"

    def by_hand(lo, hi, known=None):
        runs = 2
        assert rubs(hi) and not rubs(lo)  # the search's ends: a bracket
        if known is not None and lo < known[0] < hi:
            lo, hi = (known[0], hi) if known[1] == "damped" else (lo, known[0])
        while hi - lo > 0.125:
            mid = 0.5 * (lo + hi)
            runs += 1
            lo, hi = (lo, mid) if rubs(mid) else (mid, hi)
        return lo, hi, runs

    search = KickSearch(low=1.0, high=4.0, tolerance=0.125)
    low, high, runs = kick_threshold(face, s, speed, search)
    assert (low, high, runs) == by_hand(1.0, 4.0)
    assert high - low <= 0.125 and not rubs(low) and rubs(high)
    assert runs == 2 + 5  # the ends, then 3 / 2^5 < 0.125
    # the sweep's own run (2 clearances, damped) narrows the bracket: one run fewer
    r = run_speed(face, s, speed, kick=search)
    assert r.motion == "damped" and r.stats["pulse_amplitude"] > 0
    assert (r.stats["kick_low"], r.stats["kick_high"], r.stats["kick_runs"]) == \
        by_hand(1.0, 4.0, known=(2.0, r.motion))
    assert r.stats["kick_runs"] == 2 + 4  # the ends, then 2 / 2^4 = 0.125
    # nothing interacts up to 3 clearances: the bracket's low end is the search's high one
    low, high, runs = kick_threshold(face, s, speed, KickSearch(1.0, 3.0, 0.125))
    assert (low, high, runs) == (3.0, None, 1)


def test_the_kick_ensemble_is_the_share_of_its_runs_done_by_hand(face):
    # study.kick = "ensemble": the speed's own kick and four more (x 0.9, 0.95, 1.05, 1.1);
    # the share that interacts, against the five runs made one by one (run_speed's class)
    from contact.sweep import ENSEMBLE_MEMBERS, KickEnsemble, nominal_reach

    speed = 335.0
    s = run_settings(clearance=0.01, friction=0.5, revolutions=20.0, output_rate=5000.0,
                     pulse_reach=3.5)
    ensemble = KickEnsemble(spread=0.1)
    assert ensemble.factors() == (0.9, 0.95, 1.0, 1.05, 1.1)
    reach = nominal_reach(face, s)
    hand = [run_speed(face, dataclasses.replace(s, pulse_reach=reach * f), speed).motion
            != "damped" for f in ensemble.factors()]
    r = run_speed(face, s, speed, kick=ensemble)
    assert r.stats["rub_members"] == ENSEMBLE_MEMBERS == 5
    assert r.stats["rub_share"] == sum(hand) / 5
    assert (r.motion != "damped") == hand[2]  # the row's own verdict is the middle kick's
    with pytest.raises(ValueError, match="spread"):
        KickEnsemble(spread=1.0)
    # nine members: evenly spaced by spread / 4, the speed's own in the middle
    nine = KickEnsemble(spread=0.1, members=9).factors()
    assert nine == pytest.approx([0.9 + 0.025 * i for i in range(9)], abs=1e-15)
    assert nine[4] == 1.0
    with pytest.raises(ValueError, match="odd"):
        KickEnsemble(spread=0.1, members=4)


def test_an_interrupted_sweep_goes_on_where_it_stopped(tmp_path, face):
    # run_sweep's resume: Ctrl-C after two of five speeds, then the same sweep runs the other
    # three only, and gives the rows of an uninterrupted run; another key, other settings or
    # a damaged file run again what they concern
    from contact.engine import Interrupted, LocalEngine

    settings = run_settings(clearance=0.01, friction=0.1, revolutions=2.0,
                            output_rate=2000.0)
    speeds = [320.0, 330.0, 340.0, 350.0, 360.0]

    class Counting(LocalEngine):
        def __init__(self, stop_after=None):
            super().__init__(1)
            self.submitted, self.returned, self.stop_after = [], 0, stop_after

        def submit(self, fn, *args):
            self.submitted.append(args[2])
            return super().submit(fn, *args)

        def wait_any(self, futures):
            if self.returned == self.stop_after:
                raise KeyboardInterrupt
            done = super().wait_any(futures)
            self.returned += len(done)
            return done

    def run(engine, directory="sim", key="k", s=settings):
        return run_sweep(face, s, speeds, directory=tmp_path / directory, engine=engine,
                         resume=key)

    whole = run(Counting(), "whole")
    with pytest.raises(Interrupted, match="interrupted after 2 of 5 speeds"):
        run(Counting(stop_after=2))
    again = Counting()
    resumed = run(again)
    assert again.submitted == speeds[2:] and resumed.info["resumed"] == 2
    assert resumed.rows() == whole.rows()
    for i in range(5):  # the files too
        assert read_simulation(tmp_path / "sim" / resumed.files[i]).motion == whole.motion[i]
    done = Counting()
    assert run(done).info["resumed"] == 5 and done.submitted == []
    other = Counting()
    run(other, key="other code")
    assert other.submitted == speeds
    changed = Counting()
    run(changed, s=dataclasses.replace(settings, friction=0.2))
    assert changed.submitted == speeds
    # another model from the same files and settings (rom.basis = "auto"'s two routes write
    # into one out/sim/): nothing of the other's is reused
    stiffer = dataclasses.replace(face, disk=dataclasses.replace(face.disk,
                                                                 omega=face.disk.omega * 1.01))
    model = Counting()
    run_sweep(stiffer, dataclasses.replace(settings, friction=0.2), speeds,
              directory=tmp_path / "sim", engine=model, resume="k")
    assert model.submitted == speeds
    run(Counting(), key="k")  # the record of the first settings again
    path = tmp_path / "sim" / resumed.files[3]
    path.write_bytes(path.read_bytes()[:1000])
    damaged = Counting()
    assert run(damaged).rows() == whole.rows()
    assert damaged.submitted == [speeds[3]]


def test_progress_lines_estimate_the_time_left_from_this_runs_speeds(monkeypatch, capsys):
    # four speeds, one kept from an interrupted run (free): after 10 s for one speed, two
    # are left, 20 s; the last line has no estimate
    from contact import sweep as sw

    clock = iter([0.0, 10.0, 16.0, 30.0])
    monkeypatch.setattr(sw.time, "perf_counter", lambda: next(clock))
    lines = sw._Lines(total=4, kept=1)
    lines.finished(330.0, "sustained")
    lines.finished(335.0, "damped")
    lines.finished(340.0, "divergent")
    assert capsys.readouterr().err.splitlines() == [
        "  simulate: 2/4 speeds, 330 rad/s sustained (10 s, about 20 s left)",
        "  simulate: 3/4 speeds, 335 rad/s damped (16 s, about 8 s left)",
        "  simulate: 4/4 speeds, 340 rad/s divergent (30 s)"]
    assert [sw._duration(s) for s in (42, 200, 3900)] == ["42 s", "3 min 20 s", "1 h 05 min"]
