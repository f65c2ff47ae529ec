"""The command line: help for every command, one-line errors with exit status 2."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from modalrub.cli import main

COMMANDS = ["run", "status", "clean", "show", "export", "calibrate", "schema"]


def _modalrub(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "modalrub.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_answers_help(command, capsys):
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert "usage: modalrub " + command in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, expected",
    [
        ("[contact]\nfrictoin = 0.2\n",
         "contact.frictoin: unknown key (did you mean 'friction'?)"),
        ("[disk]\nn_blades = 'twenty'\n",
         "disk.n_blades: expected an integer in [5, 400], got 'twenty'"),
        ("[disk]\ndamping = 1.5\n", "disk.damping: expected a number in [0.0, 1.0], got 1.5"),
    ],
)
def test_bad_case_is_one_line_exit_2_nothing_written(tmp_path, text, expected):
    case = tmp_path / "bad"
    case.mkdir()
    (case / "case.toml").write_text(text)
    for command in ("run", "status", "show"):
        res = _modalrub(command, str(case))
        assert res.returncode == 2
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1, res.stderr
        assert lines[0] == f"modalrub: {case / 'case.toml'}: {expected}"
        assert "Traceback" not in res.stderr
    assert sorted(p.name for p in case.iterdir()) == ["case.toml"]


def test_missing_case_file(tmp_path):
    res = _modalrub("run", str(tmp_path / "nowhere"))
    assert res.returncode == 2
    assert res.stderr.strip() == f"modalrub: {tmp_path / 'nowhere'}: no such case file"


def test_schema_prints_every_section():
    res = _modalrub("schema")
    assert res.returncode == 0
    for section in ("[model]", "[disk]", "[casing]", "[contact]", "[time]", "[study]"):
        assert f"## {section}" in res.stdout


def test_show_json_and_csv(tmp_path, capsys):
    import csv
    import io
    import json

    case = tmp_path / "c"
    (case / "out").mkdir(parents=True)
    (case / "case.toml").write_text("")
    rows = [{"omega": 300.0, "motion": "damped", "tail_amplitude": 1e-6,
             "contact_fraction": 0.001, "max_amplitude_casing": 0.02,
             "max_amplitude_disk": 0.003, "confidence": "high", "reason": ""},
            {"omega": 330.0, "motion": "sustained", "tail_amplitude": 0.02,
             "contact_fraction": 0.8, "max_amplitude_casing": 0.03,
             "max_amplitude_disk": 0.004, "confidence": "low", "reason": "tail, too short"}]
    summary = {"case": "c", "stages": {}, "sweep": rows, "critical_speed_numerical": 330.0}
    (case / "out" / "summary.json").write_text(json.dumps(summary))
    assert main(["show", "--json", str(case)]) == 0
    # the summary, and the linear range by the case's limits (none of these rows has a
    # stress: a summary written before they were)
    assert json.loads(capsys.readouterr().out) == {**summary, "limits": {
        "yield_strength": {"casing": 345e6, "disk": 550e6}, "max_rotation": 0.1,
        "warnings": []}}
    assert main(["show", "--csv", str(case), str(case)]) == 0
    table = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert len(table) == 4  # two cases, one header
    assert [r["motion"] for r in table[:2]] == ["damped", "sustained"]
    assert table[1]["reason"] == "tail, too short"
    # rpm = rad/s * 60 / (2 pi)
    assert float(table[0]["omega_rpm"]) == pytest.approx(300.0 * 60 / (2 * 3.141592653589793),
                                                          abs=1e-3)
    assert main(["show", str(case)]) == 0
    out = capsys.readouterr().out
    assert "330.00 rad/s (3151 rpm)" in out
    assert "warning" not in out  # no analytic critical speed in this summary
    summary["critical_speed_analytic"] = 512.9  # outside 300-330 rad/s
    (case / "out" / "summary.json").write_text(json.dumps(summary))
    assert main(["show", str(case)]) == 0
    assert "warning: the analytic critical speed 512.90 rad/s lies outside the swept range " \
        "300 to 330 rad/s" in capsys.readouterr().out


@pytest.mark.slow
def test_kick_threshold_in_summary_show_and_csv(tmp_path):
    # study.kick = "threshold": each speed's row carries the kick-threshold bracket
    # (contact.sweep.kick_threshold), which show and show --csv print
    import csv
    import io
    import json

    case = tmp_path / "kick"
    case.mkdir()
    (case / "case.toml").write_text(
        "[rom]\nbasis = \"craig-bampton\"\n"
        "[study]\nspeeds = [345.0]\nkick = \"threshold\"\nkick_min = 1.0\nkick_max = 3.0\n"
        "kick_tolerance = 0.5\n[time]\nrevolutions = 4.0\n"
        "[outputs]\nanimations = false\nmode_shapes = false\nhistories = 0\n")
    res = _modalrub("run", str(case))
    assert res.returncode == 0, res.stderr
    row = json.loads((case / "out" / "summary.json").read_text())["sweep"][0]
    low, high = row["kick_low"], row["kick_high"]
    # a bracket within the search (or one of its open ends), at most 0.5 wide
    assert (low is None or 1.0 <= low) and (high is None or high <= 3.0)
    if low is not None and high is not None:
        assert 0 < high - low <= 0.5
    assert 4.0 - 1e-6 <= row["revolutions"] <= 8.0 + 1e-6
    show = _modalrub("show", str(case))
    assert show.returncode == 0 and "kick threshold (clearances)" in show.stdout
    assert "verdicts: craig-bampton alone, unchecked: rom.basis = 'craig-bampton' is not " \
        "checked against the full order" in show.stdout
    export = _modalrub("show", "--csv", str(case))
    assert export.returncode == 0, export.stderr
    table = list(csv.DictReader(io.StringIO(export.stdout)))
    assert table[0]["kick_high_clearances"] == ("" if high is None else str(high))


@pytest.mark.slow
def test_auto_basis_records_which_model_gave_each_verdict(tmp_path):
    # rom.basis = "auto" (the default): on the beam model the full order needs about twice
    # Craig-Bampton's steps, under rom.auto_direct_ratio = 3, so it runs every speed directly;
    # with the ratio at 0 the basis is checked against it (contact.checked). Either way
    # summary.json says, per speed, which model gave the verdict and which checked it, and
    # show says it in a line
    import json

    text = ('[study]\nspeeds = [300.0, 330.0, 400.0]\n[time]\nrevolutions = 4.0\n'
            "[outputs]\nanimations = false\nmode_shapes = false\nhistories = 0\n")
    runs = {}
    for name, rom in (("direct", ""), ("checked", "[rom]\nauto_direct_ratio = 0.0\n")):
        case = tmp_path / name
        case.mkdir()
        (case / "case.toml").write_text(rom + text)
        res = _modalrub("run", str(case), "--until", "simulate")
        assert res.returncode == 0, res.stderr
        runs[name] = json.loads((case / "out" / "summary.json").read_text())
        show = _modalrub("show", str(case))
        assert show.returncode == 0, show.stderr
        runs[name]["show"] = show.stdout
    for name, s in runs.items():
        v = s["verdicts"]
        assert v["route"] == name and v["cheap"] == "craig-bampton"
        assert v["reference"].startswith("full order (817 modes")
        # the planned steps, full order over basis: the step ratio of the exact propagator at
        # 800 per passage against the central scheme's limit, the same for both cases
        assert 1.5 < v["step_ratio"] < 3.0
        assert [e["omega"] for e in v["per_speed"]] == [300.0, 330.0, 400.0]
    assert runs["direct"]["verdicts"]["step_ratio"] == runs["checked"]["verdicts"]["step_ratio"]
    direct = runs["direct"]["verdicts"]
    assert {e["model"] for e in direct["per_speed"]} == {direct["reference"]}
    assert direct["checked"] == 0 and "the full order (817 modes" in runs["direct"]["show"]
    assert "not integrated: the sweep is the full order's" in runs["direct"]["show"]
    v = runs["checked"]["verdicts"]
    checked = [e for e in v["per_speed"] if e["checked_by"]]
    assert len(checked) == v["checked"] >= 2  # the ends at least
    assert {e["model"] for e in v["per_speed"]} <= {v["cheap"], v["reference"]}
    assert "verdicts: craig-bampton, checked against the full" in runs["checked"]["show"]
    # the checked speeds' rows are the reference's in both routes: the same runs (to
    # round-off, which a compiled kernel and a cached one may differ by, docs/contact.md 8)
    by_speed = {e["omega"]: e for e in v["per_speed"]}
    for a, b in zip(runs["direct"]["sweep"], runs["checked"]["sweep"], strict=True):
        if by_speed[a["omega"]]["checked_by"]:
            assert a["motion"] == b["motion"]
            assert a["contact_fraction"] == pytest.approx(b["contact_fraction"], abs=1e-3)


def test_show_says_results_are_stale_once_the_case_changed(tmp_path, capsys):
    import json

    from modalrub import driver
    from modalrub.loading import load_case
    from tests.casefiles import CHEAP

    case_dir = tmp_path / "c"
    case_dir.mkdir()
    (case_dir / "case.toml").write_text(CHEAP + "\n[contact]\nfriction = 0.1\n")
    assert driver.run_case(load_case(case_dir), until="simulate", progress=False) == 0
    assert main(["show", str(case_dir)]) == 0
    out = capsys.readouterr().out
    assert "STALE" not in out and "friction 0.1:" in out
    # the friction edited after the run: show says so and prints what was computed
    (case_dir / "case.toml").write_text(CHEAP + "\n[contact]\nfriction = 0.9\n")
    assert main(["show", str(case_dir)]) == 0
    out = capsys.readouterr().out
    assert "STALE: simulate (case changed: [contact])" in out
    assert "friction 0.1:" in out and "friction 0.9" not in out
    assert main(["show", "--json", str(case_dir)]) == 0
    assert json.loads(capsys.readouterr().out)["stale"]["simulate"] == \
        ["case changed: [contact]"]
    assert main(["show", "--csv", str(case_dir)]) == 0
    err = capsys.readouterr().err
    assert "warning: c: stale results" in err and "simulate (case changed: [contact])" in err
    # run again: current, and no longer flagged
    assert driver.run_case(load_case(case_dir), until="simulate", progress=False) == 0
    assert main(["show", str(case_dir)]) == 0
    out = capsys.readouterr().out
    assert "STALE" not in out and "friction 0.9:" in out


def test_show_data_without_results_is_nothing_on_stdout_and_a_failure(tmp_path):
    case = tmp_path / "c"
    case.mkdir()
    (case / "case.toml").write_text("")
    for form in ("--json", "--csv"):
        res = _modalrub("show", form, str(case))
        assert res.returncode == 1 and res.stdout == ""
        assert res.stderr.strip() == f"modalrub: c: no results yet (run: modalrub run {case})"
    res = _modalrub("show", str(case))  # in words: said on stdout, not a failure
    assert res.returncode == 0 and "no results yet" in res.stdout


def test_show_into_a_closed_pipe_is_silent(tmp_path):
    import json

    case = tmp_path / "c"
    (case / "out").mkdir(parents=True)
    (case / "case.toml").write_text("")
    rows = [{"omega": 300.0 + i, "motion": "damped", "tail_amplitude": 1e-6,
             "contact_fraction": 0.0, "max_amplitude_casing": 0.02,
             "max_amplitude_disk": 0.003, "confidence": "high", "reason": ""}
            for i in range(20000)]  # more than a pipe holds
    (case / "out" / "summary.json").write_text(json.dumps({"case": "c", "sweep": rows}))
    res = subprocess.run(f"'{sys.executable}' -m modalrub.cli show '{case}' | head -1",
                         shell=True, capture_output=True, text=True, timeout=120)
    assert res.stdout.startswith("c: model beam")
    assert "Broken pipe" not in res.stderr and "Traceback" not in res.stderr, res.stderr


def test_show_after_a_run_with_a_grid_set_on_the_command_line_is_not_stale(tmp_path, capsys):
    # `run --set` makes a map the case file does not hold: the report's inputs differ from
    # what the case file alone gives, which is not a change of the case
    from tests.casefiles import CHEAP

    case_dir = tmp_path / "c"
    case_dir.mkdir()
    (case_dir / "case.toml").write_text(CHEAP)
    assert main(["run", str(case_dir), "--set", "contact.friction=0,0.5"]) == 0
    capsys.readouterr()
    assert main(["show", str(case_dir)]) == 0
    out = capsys.readouterr().out
    assert "STALE" not in out and "(stale" not in out
    assert main(["show", "--csv", str(case_dir)]) == 0
    assert "stale" not in capsys.readouterr().err


def test_csv_streams_have_one_header_each_sweeps_and_maps_apart(tmp_path, capsys):
    # --csv: every case's sweep under one header; --map-csv: every map under one header
    # whose key columns are those of all the maps (a key one map does not vary: empty)
    import csv
    import io
    import json

    row = {"omega": 330.0, "motion": "sustained", "contact_fraction": 0.5,
           "confidence": "high", "tail_amplitude": 0.01, "max_amplitude_casing": 0.02,
           "max_amplitude_disk": 0.003, "reason": "", "revolutions": 200.0}

    def summary(keys, values):
        study = {"keys": keys, "combinations": 1, "runs": 1, "equivalent_runs": 1,
                 "computed": 1, "cached": 0, "engine": "local", "speed_unit": "rad/s",
                 "adaptive": False, "refine_tolerance": 1.0}
        point = {**dict(zip(keys, values, strict=True)), "omega": 330.0, "motion": "damped",
                 "contact_fraction": 0.0, "tail_amplitude": 1e-6, "confidence": "high",
                 "critical_speed_analytic": 343.6, "reason": "", "point": "p"}
        return {"sweep": [row], "study": study, "map": [point]}

    cases = []
    for name, keys, values in (("a", ["contact.friction"], [0.5]),
                               ("b", ["disk.curvature", "contact.friction"], [0.8, 0.1])):
        d = tmp_path / name
        (d / "out").mkdir(parents=True)
        (d / "case.toml").write_text("")
        (d / "out" / "summary.json").write_text(json.dumps(summary(keys, values)))
        cases.append(str(d))
    assert main(["show", "--csv", *cases]) == 0
    text = capsys.readouterr().out
    assert text.count("omega_rad_s") == 1
    assert [r["case"] for r in csv.DictReader(io.StringIO(text))] == ["a", "b"]
    assert main(["show", "--map-csv", *cases]) == 0
    text = capsys.readouterr().out
    assert text.splitlines()[0].startswith("case,contact.friction,disk.curvature,omega_rad_s,")
    table = list(csv.DictReader(io.StringIO(text)))
    assert [(r["case"], r["contact.friction"], r["disk.curvature"]) for r in table] == [
        ("a", "0.5", ""), ("b", "0.1", "0.8")]
    # a case without a map: named on stderr, exit 1, the others given
    (tmp_path / "c" / "out").mkdir(parents=True)
    (tmp_path / "c" / "case.toml").write_text("")
    (tmp_path / "c" / "out" / "summary.json").write_text(json.dumps({"sweep": [row]}))
    assert main(["show", "--map-csv", cases[0], str(tmp_path / "c")]) == 1
    out, err = capsys.readouterr()
    assert "c: no study map" in err and out.count("\na,") == 1


def test_kick_ensemble_in_summary_show_csv_and_refused_with_a_grid(tmp_path):
    # study.kick = "ensemble": each speed's row carries the share of its five kicks that
    # interact (contact.sweep.KickEnsemble), which show and show --csv print; a map refuses it
    import csv
    import io
    import json

    from tests.casefiles import CHEAP

    case = tmp_path / "ens"
    case.mkdir()
    (case / "case.toml").write_text(CHEAP.replace("speed_count = 3", "speed_count = 2")
                                    .replace("[study]", "[study]\nkick = \"ensemble\""))
    res = _modalrub("run", str(case), "--until", "simulate")
    assert res.returncode == 0, res.stderr
    rows = json.loads((case / "out" / "summary.json").read_text())["sweep"]
    for row in rows:
        assert row["rub_members"] == 5 and round(5 * row["rub_share"]) == 5 * row["rub_share"]
        assert 0.0 <= row["rub_share"] <= 1.0
    show = _modalrub("show", str(case))
    assert show.returncode == 0 and "rubs at, of the kicks (95% interval)" in show.stdout
    table = list(csv.DictReader(io.StringIO(_modalrub("show", "--csv", str(case)).stdout)))
    assert [float(t["rub_share"]) for t in table] == [r["rub_share"] for r in rows]
    (case / "case.toml").write_text(CHEAP.replace("[study]", "[study]\nkick = \"ensemble\"")
                                    + "[study.grid]\n\"contact.friction\" = [0.1, 0.5]\n")
    res = _modalrub("status", str(case))
    assert res.returncode == 2
    assert "study.kick: expected 'single' with a study grid" in res.stderr


@pytest.mark.slow
def test_ctrl_c_stops_the_workers_and_exits_130_in_one_line(tmp_path):
    # Ctrl-C (SIGINT to the process group, as a terminal sends it) during a sweep on two
    # workers: exit 130 within seconds, one line with how many speeds were done, no sweep.npz,
    # no worker left (it was a traceback from every process, and the workers ran on)
    import os
    import signal
    import time

    case = tmp_path / "c"
    case.mkdir()
    (case / "case.toml").write_text(
        '[rom]\nbasis = "craig-bampton"\n[study]\nspeeds = [330.0, 335.0, 340.0, 345.0, 350.0, '
        "355.0]\n[time]\nrevolutions = 60.0\nmax_extension = 1\n"
        "[outputs]\nanimations = false\nmode_shapes = false\nhistories = 0\n")
    proc = subprocess.Popen([sys.executable, "-m", "modalrub.cli", "run", str(case), "--jobs",
                             "2"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT,
                                                             signal.default_int_handler))
    sim = case / "out" / "sim"

    def recorded():  # speeds recorded as finished (contact.sweep.run_sweep's resume)
        try:
            return len(json.loads((sim / ".finished.json").read_text()))
        except (OSError, ValueError):
            return 0

    try:
        deadline = time.monotonic() + 100
        while not recorded() and time.monotonic() < deadline:
            time.sleep(0.05)
            assert proc.poll() is None, "the sweep ended before it was interrupted"
        os.killpg(proc.pid, signal.SIGINT)
        sent = time.monotonic()
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert time.monotonic() - sent < 15
    assert proc.returncode == 130
    # stderr is not a terminal: a line per finished speed, then the one line of the stop
    *finished, last = [line.strip() for line in err.strip().splitlines()]
    assert last.startswith("modalrub: interrupted after "), last
    done = int(last.split("after ")[1].split(" of ")[0])
    assert 1 <= done < 6 and " of 6 speeds;" in last
    # (the stop may fall between a speed's record and its line)
    assert done - 1 <= len(finished) <= done and all(
        line.startswith(f"simulate: {n}/6 speeds, ") for n, line in enumerate(finished, 1))
    assert not (sim / "sweep.npz").exists()
    # nothing of the group runs on (a stopped worker may stay a zombie until it is reaped)
    def alive():
        left = []
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == proc.pid and fields[0] != "Z":
                left.append(stat.parent.name)
        return left

    deadline = time.monotonic() + 10
    while alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not alive(), "a process of the sweep outlived it"
    # run again: the finished speeds are kept (contact.sweep.run_sweep's resume), the
    # others computed
    again = _modalrub("run", str(case), "--jobs", "2", "--until", "simulate")
    assert again.returncode == 0, again.stderr
    kept = [x for x in again.stderr.splitlines() if "kept from an earlier run" in x]
    assert len(kept) == 1 and kept[0].startswith("simulate: ") and \
        int(kept[0].split()[1]) >= done and " of 6 speeds" in kept[0]
