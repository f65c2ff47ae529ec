"""Every matplotlib figure renders for a small synthetic case: a valid, non-blank PNG of the
expected size, and the marks that carry meaning sit where the formulas put them."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

import post
from post.plots import modal_envelope
from tests.post.synthetic import OMEGA_BD, OMEGA_C, K, N, make_history

DPI = 80


def _decode(png: bytes) -> np.ndarray:
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def _check_image(fig, shape_inches):
    img = _decode(post.figure_png(fig, dpi=DPI))
    w, h = shape_inches
    assert img.shape == (round(h * DPI), round(w * DPI), 3)
    assert img.std() > 20  # not blank: black lines and colour on white
    inked = np.mean(img.sum(axis=2) < 600)  # fraction of pixels that are not near-white
    assert 0.01 < inked < 0.9
    return img


def _figures(casing, disk, history, sweep):
    return {
        "modal": (post.plot_modal_coordinates(history), (7.0, 4.6)),
        "gaps": (post.plot_gaps(history, clearance=0.01), (7.0, 5.0)),
        "gaps-short": (post.plot_gaps(history, zoom_revolutions=100), (7.0, 3.5)),
        "forces": (post.plot_contact_forces(history), (7.0, 4.6)),
        "interaction": (post.plot_interaction_diagram(omega_c=OMEGA_C, omega_bd=OMEGA_BD, k=K,
                                                      sweep=sweep), (6.0, 4.2)),
        "nodal": (post.plot_nodal_diameter_diagram(
            casing_ks=casing.ks, casing_frequencies=casing.frequencies, disk_ks=disk.ks,
            disk_frequencies=disk.frequencies, k=K, n_blades=N), (6.0, 4.0)),
        "sweep": (post.plot_sweep(sweep, critical_speed_analytic=(OMEGA_C + OMEGA_BD) / K,
                                  critical_speed_numerical=sweep.critical_speed_numerical,
                                  divergence_amplitude=0.05), (7.0, 4.6)),
        "campbell": (post.plot_campbell(
            casing_ks=casing.ks, casing_frequencies=casing.frequencies, disk_ks=disk.ks,
            disk_frequencies=disk.frequencies, k=K, n_blades=N, sweep_range=(300.0, 400.0),
            critical_speed_numerical=sweep.critical_speed_numerical), (7.6, 4.6)),
        "zzenf": (post.plot_zzenf(disk_ks=disk.ks, disk_families=_families(disk), n_blades=N,
                                  speed=(OMEGA_C + OMEGA_BD) / K, casing_ks=casing.ks,
                                  casing_frequencies=casing.frequencies, k=K), (7.0, 4.8)),
        "zzenf-one-family": (post.plot_zzenf(disk_ks=disk.ks, disk_families=disk.frequencies,
                                             n_blades=N, speed=300.0), (7.0, 4.8)),
        "heatmap": (post.plot_gap_heatmap(history, clearance=0.01), (7.0, 6.2)),
        "heatmap-short": (post.plot_gap_heatmap(history, zoom_revolutions=100), (7.0, 4.4)),
        "friction": (post.plot_friction_forces(history, tip_radius=0.4795), (7.0, 4.6)),
    }


def _families(disk, count=3):
    """(len(ks), count) frequencies: the lowest family and two higher ones (as the 2D model's
    modes files carry them)."""
    return np.column_stack([disk.frequencies * (1 + 3 * j) for j in range(count)])


@pytest.mark.parametrize("name", ["modal", "gaps", "gaps-short", "forces", "interaction",
                                  "nodal", "sweep", "campbell", "zzenf", "zzenf-one-family",
                                  "heatmap", "heatmap-short", "friction"])
def test_every_figure_is_a_valid_nonblank_png(name, casing, disk, history, sweep):
    fig, size = _figures(casing, disk, history, sweep)[name]
    _check_image(fig, size)


def test_interaction_diagram_marks_the_crossing(sweep):
    fig = post.plot_interaction_diagram(omega_c=OMEGA_C, omega_bd=OMEGA_BD, k=K, sweep=sweep)
    ax = fig.axes[0]
    # docs/model.md 1: omega_c = k Omega_ct - omega_bd, the forward casing wave omega_c / k
    ct = (OMEGA_C + OMEGA_BD) / K
    markers = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(markers) == 1
    assert np.allclose(markers[0].get_xydata(), [[ct, OMEGA_C / K]])
    # the crossing lies on the disk's counter-rotating wave Omega - omega_bd / k
    counter = [ln for ln in ax.lines if "counter" in ln.get_label()][0]
    x, y = counter.get_data()
    assert np.interp(ct, x, y) == pytest.approx(OMEGA_C / K)
    # every swept speed is drawn once, on that wave
    offsets = np.vstack([c.get_offsets() for c in ax.collections])
    assert sorted(offsets[:, 0]) == pytest.approx(sorted(sweep.omega))
    assert np.allclose(offsets[:, 1], offsets[:, 0] - OMEGA_BD / K)


def test_sweep_points_coloured_by_motion(sweep):
    fig = post.plot_sweep(sweep)
    ax = fig.axes[0]
    by_color = {}
    for c in ax.collections:
        rgb = tuple(np.round(c.get_facecolor()[0][:3], 3))
        by_color.setdefault(rgb, []).extend(c.get_offsets()[:, 0])
    import matplotlib.colors as mcolors
    for motion in set(sweep.motion):
        rgb = tuple(np.round(mcolors.to_rgb(post.MOTION_COLORS[motion]), 3))
        expected = sorted(w for w, m in zip(sweep.omega, sweep.motion, strict=True)
                          if m == motion)
        assert sorted(by_color[rgb]) == pytest.approx(expected)
    # the motion level: the tail amplitude in mm (not the pulse-set maximum), sorted by speed;
    # the synthetic damped runs' zero on the log axis's floor, a third of the smallest value
    amp = 1e3 * sweep.tail_amplitude
    line = ax.lines[0]
    assert line.get_ydata() == pytest.approx(np.where(amp > 0, amp, amp[amp > 0].min() / 3))
    assert fig.axes[1].lines[0].get_ydata() == pytest.approx(100 * sweep.contact_fraction)


def test_modal_coordinates_draw_the_envelopes(history):
    # each panel: the largest |q| of each window (one revolution, or a 40th of a short run)
    fig = post.plot_modal_coordinates(history)
    edges, peaks, window = modal_envelope(history)
    assert window == pytest.approx(0.12 / 40, rel=0.05)  # 0.12 s: 6.3 revolutions only
    t = history.time
    for i, ax in enumerate(fig.axes[:4]):
        assert ax.get_yscale() == "log" and not ax.lines
        values, drawn_edges, _ = ax.patches[0].get_data()
        assert drawn_edges == pytest.approx(edges) and values == pytest.approx(peaks[:, i])
        for j in (0, 17, len(values) - 1):
            inside = (t >= edges[j]) & ((t < edges[j + 1]) if j < len(values) - 1 else True)
            assert values[j] == pytest.approx(np.abs(history.q[inside, i]).max())


def test_gaps_one_line_per_blade_in_mm(history):
    fig = post.plot_gaps(history)
    top = fig.axes[0]
    blades = [ln for ln in top.lines if len(ln.get_xdata()) == len(history.time)]
    assert len(blades) == history.n_blades
    assert blades[5].get_ydata() == pytest.approx(1e3 * history.gap[:, 5], rel=1e-6)
    # the zoom panel spans the last 3 revolutions, 3 * 2 pi / Omega
    lo, hi = fig.axes[1].get_xlim()
    dt = history.time[1] - history.time[0]
    assert hi == pytest.approx(history.time[-1])
    assert hi - lo == pytest.approx(3 * 2 * np.pi / history.omega, abs=dt)
    # a run shorter than twice the window gets the whole-run panel only (+ the colour bar)
    assert len(post.plot_gaps(history, zoom_revolutions=100).axes) == 2
    # contact only early in the run: the detail is the contact period instead
    import dataclasses

    force = np.zeros_like(history.normal_force)
    force[100:110, 3] = 1e3
    axes = post.plot_gaps(dataclasses.replace(history, normal_force=force)).axes
    lo, hi = axes[1].get_xlim()
    assert axes[1].get_title() == "contact period"
    assert lo <= history.time[100] and hi >= history.time[109] and hi < history.time[-1] / 2


def test_contact_forces_focus_on_a_short_contact_period(history):
    import dataclasses

    force = np.zeros_like(history.normal_force)
    force[100:110, 3] = 1e3  # impacts on blade 4 only, within 1% of the run
    early = dataclasses.replace(history, normal_force=force)
    ax = post.plot_contact_forces(early).axes[0]
    lo, hi = ax.get_xlim()
    assert lo <= history.time[100] and hi >= history.time[109]
    assert hi - lo < 0.05 * (history.time[-1] - history.time[0])
    assert ax.lines[0].get_ydata().max() == pytest.approx(1e3)
    quiet = dataclasses.replace(history, normal_force=np.zeros_like(force))
    assert "no contact" in post.plot_contact_forces(quiet).axes[0].get_title()
    # contact all along: the whole run is shown
    lo, hi = post.plot_contact_forces(history).axes[0].get_xlim()
    assert (lo, hi) == pytest.approx((history.time[0], history.time[-1]))


def _marker_xy(ax, label_start):
    lines = [ln for ln in ax.lines if ln.get_label().startswith(label_start)]
    assert len(lines) == 1, [ln.get_label() for ln in ax.lines]
    return lines[0].get_xydata()


def test_campbell_crossing_is_the_summarys_critical_speed(tmp_path, casing, disk):
    from modalrub.loading import load_case
    from modalrub.stages.report import _frequency_results
    from tests.post.synthetic import write_case

    # the value the summary and the report state, from the case's own modes files
    case = load_case(write_case(tmp_path, sweep=False))
    ct = _frequency_results(case, disk, casing)["critical_speed_analytic"]
    fig = post.plot_campbell(casing_ks=casing.ks, casing_frequencies=casing.frequencies,
                             disk_ks=disk.ks, disk_frequencies=disk.frequencies, k=K,
                             n_blades=N, sweep_range=(300.0, 400.0))
    fixed, rotating = fig.axes[:2]
    for ax, y in ((fixed, OMEGA_C), (rotating, OMEGA_BD)):
        (x0, y0), = _marker_xy(ax, r"$\Omega_{ct}")
        assert abs(x0 - ct) < 1e-9 and abs(y0 - y) < 1e-9
    # the lines drawn meet there: the disk's backward wave |k Omega - omega_bd| reaches the
    # casing's omega_c in the fixed frame, the casing's forward wave |omega_c - k Omega| the
    # disk's omega_bd in the rotating frame
    for ax, name, level in ((fixed, "disk backward", OMEGA_C),
                            (rotating, "casing forward", OMEGA_BD)):
        x, y = _line(ax, name).get_data()
        ok = np.isfinite(x)
        assert np.interp(ct, x[ok], y[ok]) == pytest.approx(level, abs=1e-9)
    lines = post.campbell_lines(omega_c=OMEGA_C, omega_bd=OMEGA_BD, k=K, speeds=[ct])
    assert abs(lines["fixed"]["disk backward"][0] - lines["fixed"]["casing"][0]) < 1e-9
    assert abs(lines["rotating"]["casing forward"][0] - lines["rotating"]["disk"][0]) < 1e-9
    # forward waves: the disk's at omega_bd + k Omega (fixed), the casing's backward one at
    # omega_c + k Omega (rotating)
    x, y = _line(fixed, "disk forward").get_data()
    assert y == pytest.approx(OMEGA_BD + K * x)
    x, y = _line(rotating, "casing backward").get_data()
    assert y == pytest.approx(OMEGA_C + K * x)
    # engine orders n Omega for n = 1 .. N, EO k labelled; the sweep range shaded
    def ratio(ln):  # y / x along a line through the origin, else None
        x, y = (np.asarray(v, float) for v in ln.get_data())
        if len(x) < 3 or x[0] != 0 or y[0] != 0 or not np.all(np.isfinite(y)):
            return None
        r = y[1:] / x[1:]
        return r[0] if np.allclose(r, r[0]) else None

    slopes = sorted(round(r) for r in map(ratio, fixed.lines) if r is not None)
    assert slopes == list(range(1, N + 1))
    assert any(ln.get_label() == f"engine order {K}" for ln in fixed.lines)
    shaded = [p for p in fixed.patches if p.get_label() == "swept speeds"]
    assert len(shaded) == 1
    band = shaded[0]
    assert (band.get_x(), band.get_x() + band.get_width()) == pytest.approx((300.0, 400.0))
    # the neighbours' own crossings (k = 3, 5) are circled too, where they fall in the range
    small = [ln for ln in fixed.lines if ln.get_marker() == "o" and ln.get_markersize() == 5]
    expected = [(casing.frequency(kk) + disk.frequency(kk)) / kk for kk in (K - 1, K + 1)]
    assert sorted(ln.get_xdata()[0] for ln in small) == pytest.approx(sorted(
        e for e in expected if e <= fixed.get_xlim()[1]))


def _line(ax, name):
    hits = [ln for ln in ax.lines if ln.get_label().startswith(name)]
    assert len(hits) == 1, name
    return hits[0]


def test_campbell_needs_the_retained_k(casing, disk):
    with pytest.raises(ValueError, match="nodal diameter 40"):
        post.plot_campbell(casing_ks=casing.ks, casing_frequencies=casing.frequencies,
                           disk_ks=disk.ks, disk_frequencies=disk.frequencies, k=40)


def test_zzenf_families_zigzag_and_the_casing_at_the_critical_speed(casing, disk):
    ct = (OMEGA_C + OMEGA_BD) / K
    families = _families(disk)
    fig = post.plot_zzenf(disk_ks=disk.ks, disk_families=families, n_blades=N, speed=ct,
                          casing_ks=casing.ks, casing_frequencies=casing.frequencies, k=K)
    ax = fig.axes[0]
    drawn = [ln for ln in ax.lines if ln.get_label().startswith("disk, family")]
    assert [ln.get_label()[:14] for ln in drawn] == [f"disk, family {j}" for j in (1, 2, 3)]
    for j, ln in enumerate(drawn):
        assert ln.get_xdata() == pytest.approx(disk.ks)
        assert ln.get_ydata() == pytest.approx(families[:, j])
    # the zig-zag: harmonic h at h Omega on nodal diameter min(h mod N, N - h mod N)
    zig = _line(ax, "engine orders")
    nd, f = zig.get_data()
    h = np.arange(len(nd))
    assert f == pytest.approx(h * ct)
    assert list(nd) == [min(x % N, N - x % N) for x in h]
    assert max(nd) == N // 2 and nd[N // 2 + 1] == N // 2 - 1  # folds back at N/2
    # it climbs through every family drawn, up to the last order inside the frame
    assert f[-1] <= ax.get_ylim()[1] < f[-1] + ct and f[-1] + ct >= families.max()
    nd, _ = post.zzenf_points(2 * N + 3, N, 1.0)
    assert nd[N] == 0 and nd[N + 3] == 3 and nd[2 * N - 1] == 1  # and again at N, 3N/2
    # the casing's k wave seen from the disk lands on the disk's lowest family at Omega_ct
    (x0, y0), = _marker_xy(ax, f"casing k = {K} wave")
    assert x0 == K and abs(y0 - OMEGA_BD) < 1e-9
    # one family only: the lowest, and it says so
    one = post.plot_zzenf(disk_ks=disk.ks, disk_families=disk.frequencies, n_blades=N,
                          speed=ct).axes[0]
    assert _line(one, "disk, lowest family").get_ydata() == pytest.approx(disk.frequencies)
    assert post.zzenf_points(23, 23, 1.0)[0].tolist()[11:14] == [11, 11, 10]  # odd N


def test_gap_heatmap_shows_the_gaps(history):
    fig = post.plot_gap_heatmap(history, clearance=0.01, columns=5000)
    whole, detail, curve = fig.axes[:3]
    # blade j (row j) against time (columns), in mm, at full resolution when it fits
    image = whole.get_images()[0]
    assert np.asarray(image.get_array()) == pytest.approx(1e3 * history.gap.T)
    assert image.get_extent() == pytest.approx(
        [history.time[0], history.time[-1], 0.5, history.n_blades + 0.5])
    # a diverging scale centred at zero: contact (gap 0) sits in the middle of the colours
    norm = image.norm
    top = 1e3 * np.abs(history.gap).max()
    assert norm(0.0) == pytest.approx(0.5) and norm(top) == pytest.approx(1.0)
    assert norm(-top) == pytest.approx(0.0)
    # the detail: the last 3 revolutions at full resolution, and the blade most in contact
    lo, hi = detail.get_xlim()
    sel = history.time >= history.time[-1] - 3 * 2 * np.pi / history.omega
    assert np.asarray(detail.get_images()[0].get_array()) == pytest.approx(
        1e3 * history.gap[sel].T)
    j = int(np.argmax((history.normal_force[sel] > 0).sum(axis=0)))
    assert curve.lines[0].get_label() == f"blade {j + 1}"
    assert curve.lines[0].get_ydata() == pytest.approx(1e3 * history.gap[sel, j])
    # a run too short for a detail: the map of the run and the curve over the whole run
    short = post.plot_gap_heatmap(history, zoom_revolutions=100, columns=5000).axes
    assert len(short) == 3  # map, curve, colour bar
    j = int(np.argmax((history.normal_force > 0).sum(axis=0)))
    assert short[1].lines[0].get_ydata() == pytest.approx(1e3 * history.gap[:, j])
    # downsampled: each column keeps its window's smallest gap, so contact stays visible
    small = post.plot_gap_heatmap(history, columns=100).axes[0].get_images()[0]
    pooled = np.asarray(small.get_array())
    assert pooled.shape == (history.n_blades, 100)
    edges = np.linspace(0, len(history.time), 101).astype(int)
    assert pooled[:, 7] == pytest.approx(1e3 * history.gap[edges[7]:edges[8]].min(axis=0))
    assert pooled.min() == pytest.approx(1e3 * history.gap.min())


def test_friction_forces_are_mu_times_the_normal_forces(history):
    fig = post.plot_friction_forces(history, tip_radius=0.4795, columns=5000)
    top, bottom = fig.axes[:2]
    ft = history.friction * history.normal_force
    assert top.lines[0].get_ydata() == pytest.approx(ft.sum(axis=1))
    assert np.asarray(bottom.get_images()[0].get_array()) == pytest.approx(ft.T)
    assert top.lines[1].get_ydata()[0] == pytest.approx(ft.sum(axis=1).mean())  # the mean
    assert top.get_ylabel().endswith("(N)") and r"\mu$ = 0.1" in top.get_title()
    # the braking torque scale: R_b times the force
    torque = [a for a in top.child_axes if a.get_ylabel() == "braking torque (N m)"]
    assert len(torque) == 1
    assert torque[0]._functions[0](100.0) == pytest.approx(47.95)
    # without friction the map is empty and the total zero
    import dataclasses

    still = post.plot_friction_forces(dataclasses.replace(history, friction=0.0))
    assert not np.any(still.axes[0].lines[0].get_ydata())


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_sweep_legend_clear_of_the_data(sweep):
    fig = post.plot_sweep(sweep, critical_speed_analytic=(OMEGA_C + OMEGA_BD) / K,
                          critical_speed_numerical=sweep.critical_speed_numerical,
                          divergence_amplitude=0.05)
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    legends = fig.legends
    assert len(legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    box = legends[0].get_window_extent(renderer)
    for ax in fig.axes:
        assert not _overlaps(box, ax.get_window_extent(renderer))
    texts = [t.get_text() for t in legends[0].get_texts()]
    assert "divergence threshold 50 mm" in texts
    # off scale, the threshold is said in the legend, not over the markers
    far = post.plot_sweep(sweep, divergence_amplitude=5.0)
    assert "divergence threshold 5000 mm (off scale)" in [t.get_text()
                                                           for t in far.legends[0].get_texts()]
    assert not far.axes[0].texts


@pytest.mark.parametrize("omega_c", [OMEGA_C, 2.5 * OMEGA_C])
def test_critical_speed_label_stays_in_the_frame(omega_c, sweep):
    # the FEM case's crossing sits near the right edge of its speed axis (0 to 1.25 max)
    ct = (omega_c + OMEGA_BD) / K
    fig = post.plot_interaction_diagram(omega_c=omega_c, omega_bd=OMEGA_BD, k=K, sweep=sweep,
                                        speed_range=(0.0, 1.25 * max(400.0, ct)))
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    ax = fig.axes[0]
    label = [t for t in ax.texts if "Omega_{ct}" in t.get_text()][0]
    box, frame = label.get_window_extent(renderer), ax.get_window_extent(renderer)
    assert frame.x0 <= box.x0 and box.x1 <= frame.x1
    assert frame.y0 <= box.y0 and box.y1 <= frame.y1


def test_stress_panels_draw_the_peaks_tails_and_yield_strengths(sweep):
    # the peak over the run on top, over the tail below, in MPa, each structure's yield
    # strength as a horizontal line at its value
    import dataclasses

    peak = 1e8 * (1 + np.arange(len(sweep)))
    s = dataclasses.replace(sweep, max_stress_casing=peak, max_stress_disk=0.5 * peak,
                            tail_stress_casing=0.3 * peak, tail_stress_disk=0.1 * peak)
    fig = post.plot_stress(s, yields={"casing": 345e6, "disk": 550e6})
    top, bottom = fig.axes[:2]
    curves = [ln for ln in top.lines if len(ln.get_xdata()) == len(s)]
    assert curves[0].get_ydata() == pytest.approx(peak / 1e6)
    assert curves[1].get_ydata() == pytest.approx(0.5 * peak / 1e6)
    tails = [ln for ln in bottom.lines if len(ln.get_xdata()) == len(s)]
    assert tails[0].get_ydata() == pytest.approx(0.3 * peak / 1e6)
    levels = sorted(ln.get_ydata()[0] for ln in top.lines if len(ln.get_xdata()) == 2)
    assert levels == pytest.approx([345.0, 550.0])
    assert len(fig.axes) == 2  # no rotations in the sweep: no rotation panels
    # with rotations: a second row in mrad, the limit at its value
    s = dataclasses.replace(s, max_rotation_casing=peak * 1e-9, max_rotation_disk=peak * 2e-9,
                            tail_rotation_casing=peak * 5e-10, tail_rotation_disk=peak * 1e-10)
    fig = post.plot_stress(s, yields={"casing": 345e6, "disk": 550e6}, max_rotation=0.1)
    assert len(fig.axes) == 4
    curves = [ln for ln in fig.axes[2].lines if len(ln.get_xdata()) == len(s)]
    assert curves[1].get_ydata() == pytest.approx(peak * 2e-6)
    levels = [ln.get_ydata()[0] for ln in fig.axes[3].lines if len(ln.get_xdata()) == 2]
    assert levels == pytest.approx([100.0, 100.0])


def test_spectrogram_finds_the_tones_and_draws_the_families():
    # a casing point ringing at 140 Hz and a blade gap at 80 Hz: each panel's loudest
    # frequency is its tone (to the window's resolution), with the engine orders and the
    # lowest family of each diameter drawn as horizontal lines at their frequencies
    import dataclasses

    from post.plots import _stft
    h = make_history()
    t = np.linspace(0.0, 2.0, 40001)
    h = dataclasses.replace(h, time=t, q=np.zeros((t.size, 4)),
                            gap=np.tile(0.01 + 1e-3 * np.sin(2 * np.pi * 80.0 * t)[:, None],
                                        (1, N)),
                            normal_force=np.zeros((t.size, N)),
                            casing_point=2e-3 * np.sin(2 * np.pi * 140.0 * t))
    times, f, db = _stft(h.casing_point, t[1] - t[0], 0.5)
    assert f[np.argmax(db.mean(axis=0))] == pytest.approx(140.0, abs=2.0)
    assert times[0] == pytest.approx(0.25, abs=1e-3) and times[-1] <= 2.0
    freq = {"casing": [[2, 1, 2 * np.pi * 25.7], [4, 1, 2 * np.pi * 139.5]],
            "disk": [[4, 1, 2 * np.pi * 79.2], [4, 2, 2 * np.pi * 240.0]]}
    fig = post.plot_spectrogram(h, frequencies=freq, n_blades=N)
    casing, disk = fig.axes[:2]

    def levels(ax, color):
        return sorted(round(ln.get_ydata()[0], 1) for ln in ax.lines
                      if ln.get_linestyle() == "--" and ln.get_color() == color)

    from post.plots import _CASING_COLOR, _DISK_COLOR
    assert levels(casing, _CASING_COLOR) == [25.7, 139.5]
    assert levels(disk, _DISK_COLOR) == [79.2]  # the lowest family only
    rotation = h.omega / (2 * np.pi)
    orders = [ln.get_ydata()[0] for ln in casing.lines if ln.get_linestyle() == "-"]
    assert orders == pytest.approx([n * rotation for n in range(1, 9)])
    _check_image(fig, (7.0, 2.6 * 2 + 0.6))
