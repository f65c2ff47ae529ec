"""The study map (post.plot_study_map): a cell per run in its motion's colour, spanning
halfway to its neighbours, the analytic Omega_ct of each value as a line, a panel per value
of a second varied key; a rendered PNG that is not blank."""

from __future__ import annotations

import io

import matplotlib as mpl
import numpy as np
from PIL import Image

import post
from post.plots import MOTION_COLORS


def _rows():
    # two friction values x two curvatures; the sustained band and Omega_ct are made up
    rows = []
    for c, ct in ((0.5, 346.4), (1.0, 343.6)):
        for mu in (0.0, 0.2):
            for w in (300.0, 320.0, 330.0, 340.0, 360.0, 400.0):
                motion = "sustained" if 325 < w < 350 + 50 * mu else "damped"
                rows.append({"contact.friction": mu, "disk.curvature": c, "omega": w,
                             "motion": motion, "confidence": "low" if w == 400 else "high",
                             "critical_speed_analytic": ct})
    return rows


def test_cells_lines_and_panels():
    fig = post.plot_study_map(_rows(), ["contact.friction", "disk.curvature"])
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == ["disk.curvature = 0.5", "disk.curvature = 1"]
    for ax, ct in zip(axes, (346.4, 343.6), strict=True):
        cells = [p for p in ax.patches if isinstance(p, mpl.patches.Rectangle)]
        assert len(cells) == 2 * 6  # one per run
        by_x = {round(p.get_x() + p.get_width() / 2, 6): p for p in cells
                if p.get_y() < 0.1}  # the friction-0 row
        # the run at 330 rad/s spans from 325 to 335 (halfway to 320 and to 340)
        cell = next(p for p in cells if abs(p.get_x() - 325.0) < 1e-9 and p.get_y() < 0.1)
        assert cell.get_width() == 10.0
        assert mpl.colors.to_hex(cell.get_facecolor()) == MOTION_COLORS["sustained"]
        assert len(by_x) == 6
        end = next(p for p in cells if p.get_x() > 370 and p.get_y() < 0.1)
        assert end.get_hatch() == "////"  # a low-confidence verdict
        line = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert len(line) == 1
        np.testing.assert_array_equal(line[0].get_xdata(), [ct, ct])
        np.testing.assert_array_equal(line[0].get_ydata(), [0.0, 0.2])
    img = np.asarray(Image.open(io.BytesIO(post.figure_png(fig, dpi=60))).convert("RGB"))
    assert img.std() > 20


def test_a_string_key_is_categorical():
    rows = [dict(r, **{"rom.basis": b}) for b in ("pair", "craig-bampton")
            for r in _rows() if r["contact.friction"] == 0.0 and r["disk.curvature"] == 1.0]
    fig = post.plot_study_map(rows, ["rom.basis"])
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["pair", "craig-bampton"]
