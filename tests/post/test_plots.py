"""Every matplotlib figure renders for a small synthetic case: a valid, non-blank PNG of the
expected size, and the marks that carry meaning sit where the formulas put them."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

import post
from tests.post.synthetic import OMEGA_BD, OMEGA_C, K, N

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
    }


@pytest.mark.parametrize("name", ["modal", "gaps", "gaps-short", "forces", "interaction",
                                  "nodal", "sweep"])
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
        by_color[rgb] = sorted(c.get_offsets()[:, 0])
    import matplotlib.colors as mcolors
    for motion in set(sweep.motion):
        rgb = tuple(np.round(mcolors.to_rgb(post.MOTION_COLORS[motion]), 3))
        expected = sorted(w for w, m in zip(sweep.omega, sweep.motion, strict=True)
                          if m == motion)
        assert by_color[rgb] == pytest.approx(expected)
    # the motion level: the tail amplitude in mm (not the pulse-set maximum), sorted by speed
    line = ax.lines[0]
    assert line.get_ydata() == pytest.approx(1e3 * sweep.tail_amplitude)
    assert fig.axes[1].lines[0].get_ydata() == pytest.approx(100 * sweep.contact_fraction)


def test_modal_coordinates_draw_the_data(history):
    fig = post.plot_modal_coordinates(history)
    axes = fig.axes[:4]
    for i, ax in enumerate(axes):
        assert ax.lines[0].get_ydata() == pytest.approx(history.q[:, i])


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


def test_representative_speeds_cover_every_motion(sweep):
    idx = post.representative_speeds(sweep, 3, reference=sweep.critical_speed_numerical)
    assert sorted(set(sweep.motion[i] for i in idx)) == ["damped", "divergent", "sustained"]
    assert idx == sorted(idx, key=lambda i: sweep.omega[i])
    assert len(post.representative_speeds(sweep, 20, reference=340.0)) == len(sweep)
    assert post.representative_speeds(sweep, 1, reference=300.0) == [
        int(np.flatnonzero(np.array(sweep.motion) == "divergent")[0])]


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
