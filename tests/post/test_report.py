"""The report: a self-contained page (every image a data URI), written atomically by the
report stage, useful without a sweep, and rendered by headless Chromium with every image
loaded."""

from __future__ import annotations

import base64
import dataclasses
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

import post
from contact import read_sweep
from modalrub.loading import load_case
from modalrub.stages import report
from rom import read_modes, write_modes
from tests.post.screenshot import CHROMEDRIVER, CHROMIUM, chromium
from tests.post.synthetic import write_case

_PNG = base64.b64decode(  # a 1 x 1 PNG
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg==")


def _results():
    return {"model": "beam", "nodal_diameter": 4, "n_blades": 22, "omega_c": 876.6,
            "omega_bd": 498.0, "critical_speed_analytic": 343.65,  # (876.6 + 498.0) / 4
            "critical_speed_numerical": None,
            "frequencies": {"casing": {"2": 161.6, "4": 876.6}, "disk": {"4": 498.0}}}


def test_build_report_embeds_every_image(sweep):
    images = [post.ReportImage(group="g", key=f"i{n}", title=f"image {n}", caption="c",
                               data=_PNG) for n in range(3)]
    page = post.build_report(title="case <x>", results=_results(), images=images, sweep=sweep,
                             provenance={"run": {"steps": [1e-6, 3e-6, 2e-6], "method": "m"}})
    srcs = re.findall(r'<img src="([^"]+)"', page)
    assert len(srcs) == 3 and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert base64.b64decode(srcs[0].split(",", 1)[1]) == _PNG
    assert "case &lt;x&gt;" in page  # escaped
    assert "http" not in page  # nothing to fetch
    assert page.count("<tr>") - page.count("<tr><th") >= len(sweep)
    assert "no-sweep" not in page
    assert "1e-06 to 3e-06 (3 values)" in page  # a list of numbers shows as its range


def test_build_report_without_sweep_says_so():
    page = post.build_report(title="c", results=_results(), images=[], sweep=None)
    assert 'id="no-sweep"' in page
    assert "not determined" in page  # the simulated critical speed


def test_report_image_checks_its_input():
    with pytest.raises(ValueError, match="kind"):
        post.ReportImage(group="g", key="k", title="t", caption="c", data=_PNG, kind="jpg")
    with pytest.raises(ValueError, match="no image"):
        post.ReportImage(group="g", key="k", title="t", caption="c", data=b"")


@pytest.fixture(scope="module")
def stage_reports():
    """The report stage run on a synthetic case with a sweep and on one without."""
    root = Path(tempfile.mkdtemp(prefix="modalrub-report-"))
    pages = {}
    for name, with_sweep in (("sweep", True), ("bare", False)):
        case = load_case(write_case(root / name, sweep=with_sweep))
        assert report.run(case, jobs=1, progress=False) == {}
        pages[name] = case
    yield pages
    shutil.rmtree(root)


@pytest.mark.slow
def test_report_stage_writes_one_self_contained_page(stage_reports):
    case = stage_reports["sweep"]
    out = case.out / "report"
    # no temporaries left; the kept renders (report._RENDERS) and each figure's files beside
    # the page: PNG (the animations GIF) and, for the plots, SVG; the 3D renders have none
    page = (out / "index.html").read_text()
    keys = re.findall(r'<figure id="fig-([^"]+)">', page)
    raster = {"shape-disk", "shape-casing", "wave-disk", "wave-casing"}
    files = [f"fig-{k}.{'gif' if k.startswith('wave-') else 'png'}" for k in keys] + \
        [f"fig-{k}.svg" for k in keys if k not in raster]
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [report._RENDERS, "index.html", *files])
    assert not [p for p in (out / report._RENDERS).iterdir() if p.suffix != ".bin"]
    srcs = re.findall(r'<img src="([^"]+)"', page)
    # 5 diagrams + 2 pair images + 2 GIFs + 5 figures for each of outputs.histories runs
    assert len(srcs) == 5 + 2 + 2 + 5 * case.outputs.histories
    assert all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for s in srcs)
    assert sum(s.startswith("data:image/gif") for s in srcs) == 2
    assert "lies outside the swept range" not in page  # 343.65 in [300, 400]
    for key in ("blade_length", "friction", "speed_count"):  # the parameters table
        assert f"<code>{key}</code>" in page
    for key in ("nodal-diameter", "campbell", "zzenf", "interaction", "sweep"):
        assert f'id="fig-{key}"' in page
    for kind in ("q", "gaps", "forces", "friction"):
        assert len(re.findall(f'id="fig-{kind}-', page)) == case.outputs.histories
    # the histories: onset, worst, nearest Omega_ct (the synthetic sweep: 320, 340, then the
    # damped speed nearest 343.65 rad/s), each saying why under its heading
    sweep = read_sweep(case.out)
    chosen = post.history_speeds(sweep, case.outputs.histories, critical_speed=343.65)
    assert [sweep.omega[i] for i, _, _ in chosen] == [320.0, 340.0, 370.0]
    why = re.findall(r'<h2 id="g\d+">Time histories at Ω = ([\d.]+) rad/s \(([^)]+)\)</h2>\s*'
                     r'<p class="why">Why this speed: ([^<]+)</p>', page)
    assert [(w, t) for w, t, _ in why] == [("320.00", "onset"), ("340.00", "worst and nearest Ωct"),
                                           ("370.00", "contrast")]
    assert why[0][2].startswith("onset") and "worst" in why[1][2] and "nearest" in why[1][2]


@pytest.mark.slow
def test_report_warns_where_the_atlas_marks_the_case_failing(stage_reports, tmp_path):
    # the paper case's keys (the default basis, lagrange, mu = 0.1): no warning
    for case in stage_reports.values():
        assert "warning:" not in (case.out / "report" / "index.html").read_text()
    # the pair with the projected lagrange correction at mu = 1 (docs/atlas.md)
    case_dir = write_case(tmp_path, sweep=False)
    toml = case_dir / "case.toml"
    toml.write_text(toml.read_text().replace("[contact]\n", "[contact]\nmethod = \"lagrange\"\n"
                                             "friction = 1.0\n") + '\n[rom]\nbasis = "pair"\n')
    case = load_case(case_dir)
    report.run(case)
    page = (case.out / "report" / "index.html").read_text()
    assert '<p class="note">warning: pair basis with lagrange at high friction' in page


@pytest.mark.slow
def test_report_stage_without_sweep(stage_reports):
    page = (stage_reports["bare"].out / "report" / "index.html").read_text()
    assert 'id="no-sweep"' in page and "sweep.npz is missing" in page
    srcs = re.findall(r'<img src="([^"]+)"', page)
    assert len(srcs) == 4 + 2 + 2  # diagrams without the sweep summary, shapes, GIFs
    assert 'id="fig-campbell"' in page and 'id="fig-zzenf"' in page


def test_report_stage_bad_modes_file_writes_nothing(tmp_path):
    case = load_case(write_case(tmp_path, sweep=False))
    (case.out / "modes" / "disk.npz").write_bytes(b"not a modes file")
    with pytest.raises(ValueError, match="disk.npz"):
        report.run(case)
    assert not (case.out / "report" / "index.html").exists()


@pytest.mark.slow
@pytest.mark.skipif(not (CHROMIUM.exists() and CHROMEDRIVER.exists()),
                    reason="Debian's chromium and chromium-driver (tools/setup.sh --test)")
def test_report_renders_in_headless_chromium(stage_reports):
    driver, profile = chromium()
    try:
        for name, case in stage_reports.items():
            page = case.out / "report" / "index.html"
            driver.get(page.as_uri())
            assert driver.title == f"{case.name}: modalrub report"
            assert driver.execute_script("return document.readyState") == "complete"
            images = driver.execute_script(
                "return Array.from(document.images).map(i => "
                "[i.complete, i.naturalWidth, i.naturalHeight, i.alt])")
            expected = len(re.findall(r"<img ", page.read_text()))
            assert len(images) == expected > 0
            broken = [alt for ok, w, h, alt in images if not (ok and w > 0 and h > 0)]
            assert not broken, f"{name}: images not loaded: {broken}"
            # the page lays out: tables and headings have size
            height = driver.execute_script("return document.body.scrollHeight")
            assert height > 2000
            text = driver.find_element("tag name", "body").text
            assert "Key results" in text and "Case parameters" in text
            if name == "bare":
                assert "No speed sweep results" in text
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.mark.slow
def test_report_stage_notes_a_missing_run(tmp_path, capsys):
    case_dir = write_case(tmp_path, sweep=True)
    with open(case_dir / "case.toml", "a") as fh:  # no pyvista pictures: outputs flags
        fh.write("\n[outputs]\nmode_shapes = false\nanimations = false\n")
    case = load_case(case_dir)
    sweep = read_sweep(case.out)
    # the runs plotted for outputs.histories = 3: onset, worst, nearest Omega_ct
    shown = [i for i, _, _ in post.history_speeds(sweep, case.outputs.histories,
                                                  critical_speed=343.65)]
    (case.out / "sim" / sweep.files[shown[0]]).unlink()
    report.run(case, progress=True)
    page = (case.out / "report" / "index.html").read_text()
    assert f"time history at {sweep.omega[shown[0]]:.2f} rad/s not shown" in page
    assert len(re.findall(r"<img ", page)) == 5 + 5 * 2  # diagrams, two runs left
    assert "Mode shapes" not in page
    assert "lies outside the swept range" not in page
    assert "report" in capsys.readouterr().err  # the progress bar


@pytest.mark.slow
def test_report_notes_a_critical_speed_outside_the_sweep(tmp_path):
    case_dir = write_case(tmp_path, sweep=True)
    with open(case_dir / "case.toml", "a") as fh:
        fh.write("\n[outputs]\nmode_shapes = false\nanimations = false\nhistories = 0\n")
    case = load_case(case_dir)
    for name in ("disk", "casing"):  # the synthetic disk and casing, frequencies doubled
        path = case.out / "modes" / f"{name}.npz"
        m = read_modes(path)
        write_modes(path, dataclasses.replace(m, frequencies=2 * m.frequencies,
                                              omega=2 * m.omega))
    report.run(case)
    page = (case.out / "report" / "index.html").read_text()
    # Omega_ct = (omega_c + omega_bd) / k = 2 (876.6 + 498) / 4 = 687.3 rad/s, beyond 400
    assert "The analytic critical speed 687.30 rad/s lies outside the swept range" in page


def _table(omega, motion, tail, growth):
    from contact import SweepResult, simulation_filename

    n = len(omega)
    return SweepResult(directory=Path("."), omega=np.array(omega, float), motion=tuple(motion),
                       max_amplitude_casing=np.array(tail, float),
                       max_amplitude_disk=np.array(tail, float),
                       contact_fraction=np.zeros(n), growth_rate=np.array(growth, float),
                       files=tuple(simulation_filename(i) for i in range(n)),
                       critical_speed_numerical=None, tail_amplitude=np.array(tail, float),
                       confidence=("high",) * n, reason=("",) * n)


def test_history_speeds_pick_the_onset_and_the_worst():
    omega = [300, 310, 320, 330, 340, 350, 360, 370]
    motion = ["damped", "damped", "sustained", "sustained", "divergent", "divergent",
              "sustained", "damped"]
    tail = [1e-6, 1e-6, 0.01, 0.02, 0.05, 0.05, 0.01, 1e-6]
    growth = [-3, -3, 0.1, 0.1, 2.0, 7.0, 0.1, -3]  # 350 diverges fastest
    sweep = _table(omega, motion, tail, growth)

    def speeds(count, ct=343.0):
        return [(sweep.omega[i], why.split(":")[0]) for i, _, why in
                post.history_speeds(sweep, count, critical_speed=ct)]

    # onset 320 (the lowest not damped), worst 350 (fastest divergence), nearest Omega_ct 340
    assert speeds(3) == [(320, "onset"), (340, "nearest the analytic critical speed Ωct = "
                                               "343.00 rad/s"), (350, "worst")]
    assert speeds(2) == [(320, "onset"), (350, "worst")]  # by priority
    assert speeds(1) == [(320, "onset")]
    assert speeds(0) == []
    # more room: a damped speed for contrast (the nearest Omega_ct), then the nearest ones
    four = speeds(4)
    assert [w for w, _ in four] == [320, 340, 350, 370] and four[-1][1].startswith("a damped")
    assert len(speeds(20)) == len(omega)
    # one speed that is several things says so once
    both = post.history_speeds(sweep, 3, critical_speed=351.0)
    assert [sweep.omega[i] for i, _, _ in both] == [320, 350, 370]
    assert both[1][1] == "worst and nearest Ωct"
    assert "worst" in both[1][2] and "nearest" in both[1][2]
    # no divergence: the worst is the largest tail amplitude
    calm = _table(omega, [m.replace("divergent", "sustained") for m in motion], tail, growth)
    chosen = post.history_speeds(calm, 2, critical_speed=300.0)
    assert [calm.omega[i] for i, _, _ in chosen] == [320, 340]  # 340 and 350 tie: the lower
    assert "the largest tail amplitude of the sweep (50 mm)" in chosen[1][2]
    # all damped: no onset; the least damped and the nearest
    still = _table(omega, ["damped"] * 8, [1e-6 * (1 + i) for i in range(8)], [-3] * 8)
    chosen = post.history_speeds(still, 3, critical_speed=300.0)
    assert [still.omega[i] for i, _, _ in chosen] == [300, 310, 370]
    assert [tag for _, tag, _ in chosen] == ["nearest Ωct", "near Ωct", "worst"]


@pytest.mark.slow
def test_the_mode_shape_renders_are_kept_until_the_modes_change(tmp_path, monkeypatch):
    # the report draws the 3D mode shapes once per modes file (and drawing code): a second
    # report with the same modes takes them from out/report/.renders and embeds the same
    # bytes; new modes are drawn again
    from tests.post.synthetic import make_casing

    case = load_case(write_case(tmp_path, sweep=False))
    report.run(case)
    first = (case.out / "report" / "index.html").read_text()
    kept = sorted(p.name for p in (case.out / "report" / ".renders").iterdir())
    assert len(kept) == 4  # the pair and the wave of each structure

    def drawn(*args, **kwargs):
        raise AssertionError("drawn again")

    monkeypatch.setattr(post, "render_pair", drawn)
    monkeypatch.setattr(post, "render_travelling_wave", drawn)
    report.run(case)
    images = re.findall(r'<img src="([^"]+)"', (case.out / "report" / "index.html").read_text())
    assert set(re.findall(r'<img src="([^"]+)"', first)) == set(images)
    # other casing modes: the casing's shapes are drawn again, the disk's kept
    casing = make_casing()
    write_modes(case.out / "modes" / "casing.npz",
                dataclasses.replace(casing, pair_displacement=2 * casing.pair_displacement))
    with pytest.raises(AssertionError, match="drawn again"):
        report.run(case)
    monkeypatch.undo()
    report.run(case)
    now = sorted(p.name for p in (case.out / "report" / ".renders").iterdir())
    assert len(now) == 4 and [n for n in now if n.startswith("disk")] == \
        [n for n in kept if n.startswith("disk")]
    assert [n for n in now if n.startswith("casing")] != \
        [n for n in kept if n.startswith("casing")]
