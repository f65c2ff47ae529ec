"""What a design review reads off the figures: every engine order the ZZENF frame draws lies in
it, the modal coordinates show their growth or decay, a map's key has ticks at its values only
and its speeds in rpm too, the sweep's axes follow one rule, the Campbell diagram's engine-order
numbers do not overlap, the force axes carry their unit instead of an offset, and the report
stage writes every figure beside its page as PNG (or GIF) and, for the plots, SVG."""

from __future__ import annotations

import dataclasses
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import post
from post.plots import figure_svg, modal_envelope
from tests.post.synthetic import OMEGA_BD, OMEGA_C, K, N, make_history

CT = (OMEGA_C + OMEGA_BD) / K


def test_zzenf_frame_holds_every_engine_order_it_draws(disk):
    # the beam model's single family lies below 2 Omega_ct: the frame used to stop at the
    # family and show the first order only
    assert disk.frequencies.max() < 2 * CT
    for families in (disk.frequencies, np.column_stack([disk.frequencies,
                                                        4 * disk.frequencies])):
        ax = post.plot_zzenf(disk_ks=disk.ks, disk_families=families, n_blades=N,
                             speed=CT).axes[0]
        nd, f = [ln for ln in ax.lines if ln.get_label().startswith("engine orders")][0] \
            .get_data()
        lo, hi = ax.get_ylim()
        assert len(f) >= 4  # h = 0 to at least 3
        assert np.all((f >= lo) & (f <= hi))  # every point of the zig-zag in the frame
        assert hi >= 1.05 * families.max() and hi < f[-1] + CT  # the next order is not
        numbers = [t for t in ax.texts if t.get_text().isdigit()]
        assert sorted(int(t.get_text()) for t in numbers) == list(range(1, len(f)))


def _growing(rate=4.0, revolutions=60, omega=330.0):
    t = np.linspace(0.0, revolutions * 2 * np.pi / omega, 60001)
    w = np.array([OMEGA_C, OMEGA_C, OMEGA_BD, OMEGA_BD])
    q = 1e-4 * np.exp(rate * t)[:, None] * np.cos(w * t[:, None] + np.array([0, 1.6, 0.3, 1.9]))
    return dataclasses.replace(make_history(omega=omega), time=t, q=q,
                               gap=np.full((t.size, N), 0.01),
                               normal_force=np.zeros((t.size, N)))


def test_modal_coordinates_show_the_growth_per_revolution():
    h = _growing()
    fig = post.plot_modal_coordinates(h)
    revolution = 2 * np.pi / h.omega
    edges, peaks, window = modal_envelope(h)
    assert window == pytest.approx(revolution, rel=1e-3) and len(peaks) == 60
    for i, ax in enumerate(fig.axes[:4]):
        assert ax.get_yscale() == "log"
        values, drawn, _ = ax.patches[0].get_data()
        assert drawn == pytest.approx(edges) and values == pytest.approx(peaks[:, i])
        # e^(rate t): a straight line of slope rate on the log axis, one value a revolution
        slope = np.polyfit(0.5 * (edges[1:-1] + edges[2:]), np.log(values[1:]), 1)[0]
        assert slope == pytest.approx(4.0, rel=0.05)
        assert np.all(np.abs(h.q[:, i]) <= values[np.minimum(
            np.searchsorted(edges, h.time, side="right") - 1, len(values) - 1)] * (1 + 1e-12))
    assert "largest |q| of each revolution" in fig.get_suptitle()
    fig.draw_without_rendering()
    for ax in fig.axes[:4:2]:  # readable labels: more than one per panel
        assert len([t for t in ax.get_yticklabels() if t.get_text()]) >= 2


def _map_rows(key, values, second=None):
    rows = []
    for extra in (second[1] if second else [None]):
        for v in values:
            for w in (300.0, 320.0, 340.0, 360.0):
                row = {key: v, "omega": w, "motion": "sustained" if w == 340 else "damped",
                       "confidence": "high", "critical_speed_analytic": 343.6}
                if second:
                    row[second[0]] = extra
                rows.append(row)
    return rows


def _yticks(ax):
    return list(ax.get_yticks()), [t.get_text() for t in ax.get_yticklabels()]


def test_map_integer_key_has_ticks_at_its_values_and_rpm_on_top():
    rows = _map_rows("disk.n_blades", [22, 24], ("model.nodal_diameter", [3, 4]))
    fig = post.plot_study_map(rows, ["disk.n_blades", "model.nodal_diameter"])
    fig.draw_without_rendering()
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.get_title()]
    assert len(panels) == 2
    assert _yticks(panels[0]) == ([22.0, 24.0], ["22", "24"])  # no 22.5
    for ax in panels:
        assert list(ax.get_yticks()) == [22.0, 24.0]  # shared: the second panel's too
        # the rotation speed in rpm along the top: 300 rad/s is 2864.8 rpm
        (rpm,) = [a for a in ax.child_axes if "rpm" in a.get_xlabel()]
        assert rpm._functions[0](300.0) == pytest.approx(300.0 * 30 / np.pi)


def test_map_float_key_ticks_only_at_its_values():
    # three friction values: no tick at -0.05 below the first cell
    ax = post.plot_study_map(_map_rows("contact.friction", [0.0, 0.1, 0.2]),
                             ["contact.friction"]).axes[0]
    assert _yticks(ax) == ([0.0, 0.1, 0.2], ["0", "0.1", "0.2"])
    # 21 values: a tick at every other one, the ends kept
    values = [round(0.05 * i, 2) for i in range(21)]
    ticks, _ = _yticks(post.plot_study_map(_map_rows("contact.friction", values),
                                           ["contact.friction"]).axes[0])
    assert ticks == pytest.approx([0.1 * i for i in range(11)])
    # irregular values: only values, at least a twelfth of the span apart
    curvature = [-1.0, -0.7, -0.4, -0.2, -0.1, 0.01, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5,
                 0.6, 0.7, 0.8, 0.9, 1.0]
    ticks, _ = _yticks(post.plot_study_map(_map_rows("disk.curvature", curvature),
                                           ["disk.curvature"]).axes[0])
    assert set(ticks) <= set(curvature) and ticks[0] == -1.0 and ticks[-1] == 1.0
    assert np.diff(ticks).min() >= 2.0 / 12 - 1e-9


def test_sweep_axes_are_logarithmic_whatever_the_range(sweep):
    # the synthetic sweep spans a factor 25 (the old rule drew it linear), with zeros
    for s in (sweep, dataclasses.replace(sweep, tail_amplitude=np.geomspace(1e-9, 0.05,
                                                                            len(sweep)))):
        fig = post.plot_sweep(s, divergence_amplitude=0.05)
        assert [ax.get_yscale() for ax in fig.axes[:2]] == ["log", "log"]
    # a zero tail amplitude: a downward triangle on the floor, inside the frame
    fig = post.plot_sweep(sweep)
    ax = fig.axes[0]
    amp = 1e3 * sweep.tail_amplitude
    floor = amp[amp > 0].min() / 3
    tri = [c for c in ax.collections if len(c.get_offsets()) and
           np.allclose(c.get_offsets()[:, 1], floor)]
    assert sorted(np.concatenate([c.get_offsets()[:, 0] for c in tri])) == \
        pytest.approx(sorted(sweep.omega[amp == 0]))
    assert ax.get_ylim()[0] < floor
    assert "zero (on the log axis's floor)" in [t.get_text() for t in fig.legends[0].texts]
    assert "always" in post.plot_sweep.__doc__ and "logarithmic" in post.plot_sweep.__doc__


def test_campbell_engine_order_numbers_stay_clear_of_each_other(casing, disk):
    # the numbers along the top edge crowd where the orders' lines leave the frame close
    # together (k = 3 and 5: 10 and 11, 14 and 15 touched); each stays a point clear of the
    # others, EO k keeps its number
    for n_blades in (N, 40):
        for k in (3, 4, 5):
            ct = (casing.frequency(k) + disk.frequency(k)) / k
            fig = post.plot_campbell(casing_ks=casing.ks, casing_frequencies=casing.frequencies,
                                     disk_ks=disk.ks, disk_frequencies=disk.frequencies, k=k,
                                     n_blades=n_blades, sweep_range=(0.9 * ct, 1.1 * ct))
            fig.canvas.draw()
            renderer = fig.canvas.get_renderer()
            clear = fig.dpi / 72  # one point
            for ax in fig.axes[:2]:
                labels = [t for t in ax.texts if t.get_text().isdigit()]
                shown = [t for t in labels if t.get_visible()]
                assert str(k) in [t.get_text() for t in shown] and len(shown) >= 8
                boxes = [t.get_window_extent(renderer) for t in shown]
                for i, a in enumerate(boxes):
                    for b in boxes[i + 1:]:
                        assert (a.x1 + clear <= b.x0 or b.x1 + clear <= a.x0 or
                                a.y1 + clear <= b.y0 or b.y1 + clear <= a.y0), \
                            (n_blades, k, [t.get_text() for t in shown])


def _heavy(history, scale):
    return dataclasses.replace(history, normal_force=scale * history.normal_force)


@pytest.mark.parametrize(("peak", "units"), [(1e5, ("kN", "kN")), (3e7, ("MN", "kN")),
                                             (500.0, ("N", "N"))])
def test_force_axes_carry_their_unit_and_no_offset(history, peak, units):
    # the unit follows the summed force: 3e7 N of contact force is 3e6 N of friction at 0.1
    h = _heavy(history, peak / history.normal_force.sum(axis=1).max())
    figures = (post.plot_contact_forces(h), post.plot_friction_forces(h, tip_radius=0.4795))
    for fig, unit, mu in zip(figures, units, (1.0, h.friction), strict=True):
        fig.canvas.draw()
        top, _, bar = fig.axes[:3]
        axes = [top.yaxis, bar.yaxis] + [a.yaxis for a in top.child_axes]
        assert len(axes) == (2 if mu == 1.0 else 3)  # the friction's torque scale
        for axis in axes:
            assert axis.get_offset_text().get_text() == ""
            assert axis.get_label_text().endswith((f"({unit})", f"({unit} m)"))
        factor = {"N": 1.0, "kN": 1e-3, "MN": 1e-6}[unit]
        assert top.lines[0].get_ydata().max() == pytest.approx(factor * mu * peak)


def test_report_image_files_and_links():
    png = post.figure_png(post.plot_zzenf(disk_ks=np.arange(1, 5), n_blades=8, speed=100.0,
                                          disk_families=np.array([50.0, 80, 90, 95])))
    image = post.ReportImage(group="g", key="zzenf", title="t", caption="c", data=png,
                             svg=b"<svg/>")
    assert image.files() == {"fig-zzenf.png": png, "fig-zzenf.svg": b"<svg/>"}
    gif = post.ReportImage(group="g", key="wave-disk", title="t", caption="c", data=b"GIF8",
                           kind="gif")
    assert list(gif.files()) == ["fig-wave-disk.gif"]
    with pytest.raises(ValueError, match="names files"):
        post.ReportImage(group="g", key="../x", title="t", caption="c", data=png)
    page = post.build_report(title="c", results={}, images=[image, gif], links=True)
    assert re.findall(r'href="([^"]+)"', page)[-3:] == ["fig-zzenf.png", "fig-zzenf.svg",
                                                        "fig-wave-disk.gif"]
    assert "fig-zzenf.svg" not in post.build_report(title="c", results={}, images=[image])


def test_figure_svg_is_a_vector_drawing(history):
    svg = figure_svg(post.plot_modal_coordinates(history))
    root = ET.fromstring(svg)
    assert root.tag.endswith("svg") and root.findall(".//{http://www.w3.org/2000/svg}path")
    assert svg == figure_svg(post.plot_modal_coordinates(history))  # no date inside


@pytest.mark.slow
def test_report_stage_writes_each_figure_beside_the_page(tmp_path):
    from modalrub.loading import load_case
    from modalrub.stages import report
    from tests.post.synthetic import write_case

    case_dir = write_case(tmp_path, sweep=True)
    with open(case_dir / "case.toml", "a") as fh:  # no 3D renders: the plots only
        fh.write("\n[outputs]\nmode_shapes = false\nanimations = false\nhistories = 1\n")
    case = load_case(case_dir)
    out = case.out / "report"
    out.mkdir(parents=True)
    (out / "fig-q-999.00.svg").write_text("<svg/>")  # a figure no longer drawn
    report.run(case)
    page = (out / "index.html").read_text()
    keys = re.findall(r'<figure id="fig-([^"]+)">', page)
    assert len(keys) == 5 + 5 and "campbell" in keys and "q-320.00" in keys
    expected = sorted([f"fig-{k}.png" for k in keys] + [f"fig-{k}.svg" for k in keys])
    assert sorted(p.name for p in out.glob("fig-*")) == expected
    assert not [p for p in out.iterdir() if p.name.startswith(".") and p.is_file()]
    embedded = dict(zip(keys, re.findall(r'<img src="data:image/png;base64,([^"]+)"', page),
                        strict=True))
    import base64

    for key in keys:
        assert (out / f"fig-{key}.png").read_bytes() == base64.b64decode(embedded[key])
        svg = ET.fromstring((out / f"fig-{key}.svg").read_bytes())
        assert svg.tag.endswith("svg")
        assert f'href="fig-{key}.svg"' in page
    width = float(ET.fromstring((out / "fig-campbell.svg").read_bytes()).get("width")[:-2])
    assert width == pytest.approx(7.6 * 72)  # points: the figure's size, at any scale
