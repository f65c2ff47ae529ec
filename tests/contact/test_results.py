"""The per-speed result files (contact/encoding.py) and sweep.npz (contact/results.py): the
format-3 round trip, its size against the uncompressed layout, the version-2 files still read
and other versions refused."""

import json
import os

import numpy as np
import pytest

from contact.encoding import (
    READABLE_VERSIONS,
    RESULT_FORMAT_VERSION,
    SimulationResult,
    read_simulation,
    write_simulation,
)
from contact.sweep import run_speed
from rom import reduced_interface
from rom.files import write_npz
from tests.casefiles import run_settings
from tests.rom.synthetic import casing_modes, disk_modes


def _result(n=400, nb=5, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 5e-5 + 1e-7 * (np.arange(n) % 3)  # nearly, not exactly, even
    q = np.column_stack([np.sin(300 * t + p) * a for p, a in
                         ((0, 1e-2), (1, -3e-3), (2, 4e-5), (3, 1e-9))])
    gap = 0.01 + 1e-3 * np.sin(900 * t[:, None] + np.arange(nb)) + 1e-7 * rng.normal(size=(n, nb))
    gap[n // 2: n // 2 + 7, 1] = [0.0, 1e-21, -1e-12, 3e-300, 0.0, -0.0, 5e-9]  # in contact
    force = np.where(gap < 1e-8, rng.uniform(0, 1e4, size=(n, nb)), 0.0)
    return SimulationResult(omega=330.5, time=t, q=q, gap=gap, normal_force=force,
                            blade_angles=np.arange(nb) * 2 * np.pi / nb, friction=0.15,
                            step=2.5e-6, method="lcp", model="beam", motion="sustained",
                            status="completed", stats={"steps": 1.0e6, "confidence": "high"})


def _f32(a):
    return a.astype(np.float32).astype(np.float64)


def test_round_trip_exact_times_float32_histories(tmp_path):
    r = _result()
    write_simulation(tmp_path / "s.npz", r)
    back = read_simulation(tmp_path / "s.npz")
    np.testing.assert_array_equal(back.time, r.time)  # float64, exact
    for name in ("q", "gap", "normal_force"):  # float32 precision, returned as float64
        got, sent = getattr(back, name), getattr(r, name)
        assert got.dtype == np.float64 and got.shape == sent.shape
        np.testing.assert_array_equal(got, _f32(sent))
        np.testing.assert_allclose(got, sent, rtol=np.finfo(np.float32).eps, atol=1e-37)
    np.testing.assert_array_equal(back.blade_angles, r.blade_angles)
    assert (back.omega, back.friction, back.step) == (r.omega, r.friction, r.step)
    assert (back.method, back.model, back.motion, back.status) == \
        (r.method, r.model, r.motion, r.status)
    assert back.stats == r.stats
    with np.load(tmp_path / "s.npz") as z:
        assert int(z["format_version"]) == RESULT_FORMAT_VERSION == 3
        assert z["normal_force"].dtype == np.float32  # a plain array
        assert set(json.loads(str(z["encoding"]))) == {"time", "q", "gap"}


@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_round_trip_of_short_runs(tmp_path, n):
    r = _result()
    short = SimulationResult(**{**r.__dict__, "time": r.time[:n], "q": r.q[:n],
                                "gap": r.gap[:n], "normal_force": r.normal_force[:n]})
    write_simulation(tmp_path / "s.npz", short)
    back = read_simulation(tmp_path / "s.npz")
    assert back.time.shape == (n,) and back.gap.shape == (n, 5) and back.q.shape == (n, 4)
    np.testing.assert_array_equal(back.time, short.time)
    np.testing.assert_array_equal(back.gap, _f32(short.gap))


def test_values_beyond_float32_are_kept_exactly(tmp_path):
    r = _result(n=50)
    gap, q = r.gap.copy(), r.q.copy()
    gap[-1, 0], q[-1, 2] = 5.8e290, -1e300
    big = SimulationResult(**{**r.__dict__, "gap": gap, "q": q})
    write_simulation(tmp_path / "s.npz", big)
    back = read_simulation(tmp_path / "s.npz")
    np.testing.assert_array_equal(back.gap, gap)  # stored as float64 when it must
    np.testing.assert_array_equal(back.q, q)


def test_a_run_file_is_far_smaller_than_the_uncompressed_layout(tmp_path):
    face = reduced_interface(disk_modes(), casing_modes())
    s = run_settings(clearance=0.01, friction=0.1, method="lcp", revolutions=3.0,
                     output_rate=20000.0)
    r = run_speed(face, s, 330.0)
    assert r.time.size > 500 and r.normal_force.max() > 0  # a run with contact
    write_simulation(tmp_path / "v3.npz", r)
    # the uncompressed baseline: format 2's layout (np.savez, q in float64, gaps and forces
    # in float32)
    write_npz(tmp_path / "v2.npz", _v2_arrays(r), version=2, info={})
    v2, v3 = (os.path.getsize(tmp_path / f) for f in ("v2.npz", "v3.npz"))
    assert v3 < 0.5 * v2, (v2, v3)
    back = read_simulation(tmp_path / "v3.npz")
    np.testing.assert_array_equal(back.time, r.time)
    np.testing.assert_array_equal(back.gap, _f32(r.gap))


def _v2_arrays(r):
    return {"omega": np.array(r.omega), "time": r.time, "q": r.q,
            "gap": r.gap.astype(np.float32), "normal_force": r.normal_force.astype(np.float32),
            "blade_angles": r.blade_angles, "friction": np.array(r.friction),
            "step": np.array(r.step), "method": np.array(r.method), "model": np.array(r.model),
            "motion": np.array(r.motion), "status": np.array(r.status),
            "stats": np.array(json.dumps(r.stats))}


def test_format_2_files_are_still_read(tmp_path):
    assert 2 in READABLE_VERSIONS
    r = _result()
    write_npz(tmp_path / "old.npz", _v2_arrays(r), version=2, info={})
    back = read_simulation(tmp_path / "old.npz")
    np.testing.assert_array_equal(back.time, r.time)
    np.testing.assert_array_equal(back.q, r.q)  # float64 in version 2
    np.testing.assert_array_equal(back.gap, _f32(r.gap))
    assert back.motion == r.motion and back.stats == r.stats


@pytest.mark.parametrize("version", [1, 4])
def test_other_versions_are_refused_naming_the_version(tmp_path, version):
    write_npz(tmp_path / "other.npz", _v2_arrays(_result()), version=version, info={})
    with pytest.raises(ValueError, match=rf"other.npz: simulation file of format_version "
                       rf"{version}; this modalrub reads versions 2 and 3"):
        read_simulation(tmp_path / "other.npz")


def test_a_damaged_encoding_is_one_error_naming_the_file(tmp_path):
    import zipfile

    r = _result()
    write_simulation(tmp_path / "s.npz", r)
    with zipfile.ZipFile(tmp_path / "s.npz") as zf:
        members = {i.filename: zf.read(i) for i in zf.infolist()}
    with zipfile.ZipFile(tmp_path / "bad.npz", "w") as zf:
        for name, data in members.items():
            if name == "encoding.npy":
                with zf.open(name, "w") as fh:
                    spec = {"time": {"dtype": "<f8", "shape": [3], "delta": 1}}
                    np.lib.format.write_array(fh, np.array(json.dumps(spec)))
            else:
                zf.writestr(name, data)
    with pytest.raises(ValueError, match=r"bad.npz: .*(time|q).*encoding"):
        read_simulation(tmp_path / "bad.npz")
    with pytest.raises(ValueError, match="not a readable"):
        read_simulation(tmp_path / "missing.npz")


def test_sweep_file_round_trip_and_format_2_read(tmp_path):
    from contact.results import SweepResult, read_sweep, write_sweep

    sweep = SweepResult(directory=tmp_path, omega=np.array([300.0, 310.0]),
                        motion=("damped", "sustained"),
                        max_amplitude_casing=np.array([1e-3, 2e-2]),
                        max_amplitude_disk=np.array([1e-4, 3e-3]),
                        contact_fraction=np.array([0.0, 0.25]),
                        growth_rate=np.array([-1.5, 0.1]), files=("speed-000.npz",
                                                                  "speed-001.npz"),
                        critical_speed_numerical=310.0,
                        tail_amplitude=np.array([4.0054633594841105e-07, 2.6e-2]),
                        confidence=("high", "low"), reason=("", "near"),
                        info={"method": "lcp", "steps": [1.0, 2.0]})
    write_sweep(tmp_path / "sweep.npz", sweep)
    back = read_sweep(tmp_path)
    for name in ("omega", "tail_amplitude", "growth_rate", "contact_fraction"):
        np.testing.assert_array_equal(getattr(back, name), getattr(sweep, name))  # exact
    assert (back.motion, back.confidence, back.reason, back.files, back.info) == \
        (sweep.motion, sweep.confidence, sweep.reason, sweep.files, sweep.info)
    assert back.critical_speed_numerical == 310.0
    # the same arrays written by version 2's writer (uncompressed) read alike
    with np.load(tmp_path / "sweep.npz") as z:
        arrays = {k: z[k] for k in z.files if k not in ("format_version", "info_keys",
                                                        "info_values")}
    write_npz(tmp_path / "sweep.npz", arrays, version=2, info={})
    old = read_sweep(tmp_path)
    np.testing.assert_array_equal(old.tail_amplitude, sweep.tail_amplitude)
    assert old.motion == sweep.motion
    write_npz(tmp_path / "sweep.npz", arrays, version=7, info={})
    with pytest.raises(ValueError, match="sweep file of format_version 7"):
        read_sweep(tmp_path)


def test_row_names_the_rubbing_pattern_and_keeps_it_through_the_files(tmp_path):
    # a run whose tail gaps carry a 2-diameter wave (power 9) and a 1-diameter one (power
    # 1) over 10 blades, one blade rubbing: the row's patterns are those shares (closed
    # form, contact.classify.blade_harmonics), and they survive sweep.npz and a study's record
    from contact.results import Row, SweepResult, read_sweep, write_sweep

    n, nb = 300, 10
    theta = 2 * np.pi * np.arange(nb) / nb
    t = np.arange(n) * 1e-4
    gap = 0.01 + 3e-3 * np.cos(2 * theta - 500 * t[:, None]) + 1e-3 * np.cos(theta)
    force = np.zeros((n, nb))
    force[:, 0] = 100.0  # blade 0 alone: every harmonic alike, 1/(N/2 + ...) each
    r = SimulationResult(omega=330.0, time=t, q=np.zeros((n, 4)), gap=gap,
                         normal_force=force, blade_angles=theta, friction=0.1, step=1e-6,
                         method="lagrange", model="beam", motion="sustained",
                         status="completed",
                         stats={"max_amplitude_casing": 1e-2, "max_amplitude_disk": 1e-3,
                                "contact_fraction": 0.5, "growth_rate": 0.0,
                                "tail_amplitude": 1e-2, "confidence": "high",
                                "confidence_reason": "", "solver_failures": 0.0,
                                "revolutions": 5.0})
    row = Row.of(r)
    assert (row.gap_harmonic, row.gap_pattern) == (2, "2 (90%), 1 (10%)")
    # one blade's force: a flat spectrum, h = 0 and N/2 once, the others twice, of N
    assert row.force_pattern == "1 (20%), 2 (20%), 3 (20%)"
    damped = Row.of(SimulationResult(**{**r.__dict__, "normal_force": np.zeros((n, nb)),
                                        "motion": "damped"}))
    assert (damped.gap_pattern, damped.force_pattern, damped.gap_harmonic) == ("", "", 2)
    sweep = SweepResult.from_rows(tmp_path, [damped, row], ("a.npz", "b.npz"), {})
    write_sweep(tmp_path / "sweep.npz", sweep)
    back = read_sweep(tmp_path).rows()
    assert [(b.gap_harmonic, b.gap_pattern, b.force_pattern) for b in back] == \
        [(2, "", ""), (2, row.gap_pattern, row.force_pattern)]
    assert Row.from_dict(row.as_dict()) == row
    old = {k: v for k, v in row.as_dict().items()
           if k not in ("gap_harmonic", "gap_pattern", "force_pattern")}
    assert Row.from_dict(old).gap_pattern is None  # a record written before: read, unnamed
    assert row.summary()["gap_pattern"] == "2 (90%), 1 (10%)"


def test_a_speed_file_of_another_run_is_not_read_as_the_sweeps(tmp_path):
    # out/sim/ after a run interrupted over an earlier one: sweep.npz of the earlier run
    # (mu = 0.15), one speed file rewritten by the later (mu = 0.9)
    from contact.results import Row, SweepResult, read_sweep, write_sweep
    from rom.files import DamagedFileError

    r = _result()
    stats = {"max_amplitude_casing": 1e-2, "max_amplitude_disk": 1e-3,
             "contact_fraction": 0.1, "growth_rate": 0.0, "tail_amplitude": 1e-3,
             "confidence": "high", "confidence_reason": "", "solver_failures": 0.0,
             "revolutions": 5.0}
    r = SimulationResult(**{**r.__dict__, "stats": {**r.stats, **stats}})
    write_simulation(tmp_path / "speed-000.npz", r)
    sweep = SweepResult.from_rows(tmp_path, [Row.of(r)], ("speed-000.npz",),
                                  {"friction": 0.15, "method": "lcp"})
    write_sweep(tmp_path / "sweep.npz", sweep)
    assert read_sweep(tmp_path).simulation(0).friction == 0.15
    write_simulation(tmp_path / "speed-000.npz",
                     SimulationResult(**{**r.__dict__, "friction": 0.9}))
    with pytest.raises(DamagedFileError, match=r"speed-000.npz: not the run of this sweep "
                                               r"\(friction 0.9 against the sweep's 0.15\)"):
        read_sweep(tmp_path).simulation(0)
