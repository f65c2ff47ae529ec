"""The paper's plots with matplotlib (Agg, no display): each function takes results, returns a
:class:`matplotlib.figure.Figure` and computes nothing but what it draws.

Frames (docs/model.md 1): in the fixed frame the casing's k-nodal-diameter waves travel at
+- omega_c / k and the disk's at Omega +- omega_bd / k; the casing's forward wave meets the
disk's counter-rotating wave at Omega_ct = (omega_c + omega_bd) / k.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from contact import MOTIONS, SimulationResult, SweepResult
from contact.energy import zone_leaders
from rom.bases import fold
from rom.coincidence import KINDS
from rom.interface import critical_speed

__all__ = ["MOTION_COLORS", "campbell_lines", "figure_png", "figure_svg", "modal_envelope",
           "plot_campbell", "plot_contact_forces", "plot_energy_by_diameter",
           "plot_friction_forces", "plot_gap_heatmap", "plot_gaps",
           "plot_interaction_diagram", "plot_modal_coordinates", "plot_nodal_diameter_diagram",
           "plot_stress", "plot_study_map", "plot_sweep", "plot_zzenf", "zzenf_points"]

#: one colour per motion class, used by every plot and the report's table
MOTION_COLORS = {"damped": "#2c7bb6", "sustained": "#e69f00", "divergent": "#d7191c",
                 "permanent_contact": "#7b3294"}

# The paper's figures: serif type, thin black lines, ticks inside, boxed axes.
_STYLE = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 9,
    "axes.linewidth": 0.8,
    "axes.labelsize": 9,
    "axes.titlesize": 9,
    "lines.linewidth": 0.7,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "legend.frameon": False,
    "legend.fontsize": 8,
    "savefig.dpi": 110,
}


def _figure(width: float, height: float) -> Figure:
    """A figure of ``width`` x ``height`` inches on its own Agg canvas (no pyplot state)."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def figure_png(fig: Figure, *, dpi: float = 110) -> bytes:
    """The figure as PNG bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def figure_svg(fig: Figure) -> bytes:
    """The figure as SVG bytes: lines and text as vectors (text as paths, so that it looks the
    same without the fonts), colour maps and spectrograms as embedded images; no date in the
    metadata, so that the same figure gives the same bytes."""
    buf = io.BytesIO()
    with mpl.rc_context({"svg.hashsalt": "modalrub"}):  # the elements' ids, else random
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def _motion_legend(ax, motions: Sequence[str], **kw) -> None:
    handles = [mpl.lines.Line2D([], [], ls="none", marker="o", ms=5, color=MOTION_COLORS[m],
                                label=m.replace("_", " ")) for m in MOTIONS if m in motions]
    if handles:
        ax.legend(handles=handles, **kw)


def _stft(x: np.ndarray, dt: float, segment: float):
    """(times s, frequencies Hz, power dB) of ``x`` sampled every ``dt``: Hann-windowed
    segments of ``segment`` seconds, overlapping by three quarters."""
    n = max(16, int(round(segment / dt)))
    hop = max(1, n // 4)
    starts = np.arange(0, max(x.size - n, 0) + 1, hop)
    window = np.hanning(n)
    frames = np.stack([(x[i:i + n] - x[i:i + n].mean()) * window for i in starts])
    power = np.abs(np.fft.rfft(frames, axis=1)) ** 2
    db = 10 * np.log10(power + power.max() * 1e-12 + 1e-300)
    return (starts + n / 2) * dt, np.fft.rfftfreq(n, dt), db


def plot_spectrogram(history: SimulationResult, *, frequencies: dict | None = None,
                     n_blades: int | None = None, max_frequency: float | None = None,
                     orders: int = 12) -> Figure:
    """Spectrograms of a casing point (its first interface point, fixed frame; top) and of the
    first blade's gap (rotating frame; bottom) over the run, with the engine orders
    n Omega / 2 pi (grey) and, given ``frequencies`` (a sweep's info: contact.energy's
    group_frequencies), the lowest family of each nodal diameter drawn over them: the
    casing's diameters at their frequencies on top, the disk's at theirs below (labels: the
    diameter; the disk's only where they clear each other). Power in dB relative to each
    panel's peak."""
    dt = float(np.median(np.diff(history.time)))
    span = float(history.time[-1] - history.time[0])
    rotation = history.omega / (2 * np.pi)
    segment = min(0.5, span / 4)
    series = []
    if history.casing_point is not None:
        series.append(("casing point (fixed frame)", history.casing_point, "casing"))
    series.append(("blade 1 gap (rotating frame)", history.gap[:, 0], "disk"))
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 2.6 * len(series) + 0.6)
        axes = np.atleast_1d(fig.subplots(len(series), 1, sharex=True))
        mesh = None
        for ax, (title, x, part) in zip(axes, series, strict=True):
            lines = [] if frequencies is None else [
                (nd, w / (2 * np.pi)) for nd, fam, w in frequencies[part] if fam == 1 and
                (nd > 0 if part == "casing" else n_blades is None or nd <= n_blades // 2)]
            # the casing up to the 8th engine order; the disk's band (its lowest families
            # crowd below the first few orders) with room above it
            top = max_frequency or (8.5 * rotation if part == "casing" else max(
                3.5 * rotation, 1.6 * max((hz for _, hz in lines), default=0.0)))
            t, f, db = _stft(np.asarray(x, dtype=float), dt, segment)
            keep = f <= top
            mesh = ax.pcolormesh(t, f[keep], (db[:, keep] - db.max()).T, shading="nearest",
                                 cmap="Greys", vmin=-60, vmax=0, rasterized=True)
            for n in range(1, orders + 1):
                if n * rotation <= top:
                    ax.axhline(n * rotation, color="0.55", lw=0.5, ls="-")
                    ax.annotate(f"{n}EO", xy=(1.0, n * rotation), xycoords=("axes fraction",
                                "data"), xytext=(2, 0), textcoords="offset points",
                                fontsize=6, color="0.4", va="center")
            color = _CASING_COLOR if part == "casing" else _DISK_COLOR
            labelled = -np.inf
            for nd, hz in sorted(lines, key=lambda x: x[1]):
                if hz > top:
                    continue
                ax.axhline(hz, color=color, lw=0.6, ls="--")
                if hz - labelled > 0.035 * top:  # a label where it clears the last one
                    labelled = hz
                    ax.annotate(f"{nd}", xy=(0.0, hz), xycoords=("axes fraction", "data"),
                                xytext=(-2, 0), textcoords="offset points", fontsize=6,
                                color=color, ha="right", va="center")
            ax.set_ylim(0, top)
            ax.set_ylabel("frequency (Hz)")
            ax.set_title(title)
        axes[-1].set_xlabel("time (s)")
        fig.colorbar(mesh, ax=list(axes), label="power (dB)", shrink=0.8, pad=0.06)
        fig.suptitle(_history_title(history) + ": grey lines the engine orders; dashed the "
                     "lowest family by nodal diameter", fontsize=8)
    return fig


def modal_envelope(history: SimulationResult, *, window_revolutions: float = 1.0,
                   min_windows: int = 40) -> tuple[np.ndarray, np.ndarray, float]:
    """(edges (w + 1,) s, peaks (w, 4), window s): the largest |q| of each modal coordinate
    over consecutive windows of ``window_revolutions`` rotor revolutions, or of a
    ``min_windows``-th of the run when it holds fewer windows than that (a short run still
    shows a trend); the last window takes the remainder (half a window to one and a half).
    The envelope of the oscillation: what grows or decays."""
    t = np.asarray(history.time, float)
    span = float(t[-1] - t[0])
    window = window_revolutions * 2 * np.pi / history.omega if history.omega > 0 else span
    if span > 0 and span / window < min_windows:
        window = span / min_windows
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    size = max(1, int(round(window / dt)))
    starts = np.arange(0, t.size, size)
    if starts.size > 1 and t.size - starts[-1] < size / 2:  # a short remainder joins the last
        starts = starts[:-1]
    peaks = np.maximum.reduceat(np.abs(np.asarray(history.q, float)), starts, axis=0)
    edges = np.append(t[starts], t[-1])
    return edges, peaks, size * dt


def _log_ticks(ax) -> None:
    """Readable ticks on the log y axis of ``ax`` over its current limits, in plain numbers
    ("0.005"): about a tenth of a decade apart within half a decade, 1, 1.5, 2, 3, 5 and 7
    within a decade, 1, 2 and 5 per decade up to three decades; over more, one tick a decade
    or fewer, in powers of ten."""
    lo, hi = ax.get_ylim()
    decades = np.log10(hi / lo) if lo > 0 and hi > lo else 0.0
    if decades <= 3:
        subs = ((1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0) if decades < 0.5 else
                (1.0, 1.5, 2.0, 3.0, 5.0, 7.0) if decades < 1 else (1.0, 2.0, 5.0))
        ax.yaxis.set_major_locator(mpl.ticker.LogLocator(subs=subs))
        ax.yaxis.set_major_formatter(mpl.ticker.FuncFormatter(lambda x, _: f"{x:g}"))
    else:
        ax.yaxis.set_major_locator(mpl.ticker.LogLocator(numticks=7))
        ax.yaxis.set_major_formatter(mpl.ticker.LogFormatterSciNotation())
    ax.yaxis.set_minor_formatter(mpl.ticker.NullFormatter())


def plot_modal_coordinates(history: SimulationResult, *, title: str = "",
                           window_revolutions: float = 1.0) -> Figure:
    """The envelopes of the four modal coordinates against time: casing q_c1, q_c2 (top),
    disk q_b1, q_b2 (bottom), each the largest |q| of every window of ``window_revolutions``
    revolutions (:func:`modal_envelope`), on a logarithmic scale shared by a structure's two
    coordinates: an exponential growth or decay is a straight line, a sustained motion a
    level one. (The raw coordinates oscillate hundreds of times a second: over a run of many
    revolutions they fill their panels. Their frequencies are the spectrogram's,
    :func:`plot_spectrogram`.)

    Units: the coordinates are mass-normalised, kg^1/2 m (the interface moves by alpha q
    metres, alpha the pattern's peak per unit coordinate).
    """
    edges, peaks, window = modal_envelope(history, window_revolutions=window_revolutions)
    revolution = 2 * np.pi / history.omega if history.omega > 0 else np.inf
    per = (("revolution" if window_revolutions == 1 else f"{window_revolutions:g} revolutions")
           if abs(window - window_revolutions * revolution) < 0.01 * window
           else f"{1e3 * window:.3g} ms")
    names = ("q_{c1}", "q_{c2}", "q_{b1}", "q_{b2}")
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 4.6)
        axes = fig.subplots(2, 2, sharex=True, sharey="row")
        for i, ax in enumerate(axes.flat):
            ax.stairs(np.where(peaks[:, i] > 0, peaks[:, i], np.nan), edges, color="k",
                      lw=0.8, baseline=None)
            ax.set_yscale("log")
            ax.set_xlim(edges[0], edges[-1])
            ax.set_title(("casing", "casing", "bladed disk", "bladed disk")[i]
                         + f", mode {i % 2 + 1}: largest $|{names[i]}|$")
            ax.grid(True, which="major", axis="y", color="0.88", lw=0.5)
        for row in axes:
            _log_ticks(row[0])
            row[0].set_ylabel(r"$|q|$ (kg$^{1/2}$ m)")
        for ax in axes[1]:
            ax.set_xlabel("time (s)")
        fig.suptitle(title or f"{_history_title(history)}: modal coordinates, the largest "
                     f"|q| of each {per}")
    return fig


def _history_title(history: SimulationResult) -> str:
    text = rf"$\Omega$ = {history.omega:.1f} rad/s"
    return text + (f", {history.motion.replace('_', ' ')}" if history.motion else "")


def _contact_period(history: SimulationResult, focus: float) -> tuple[float, float] | None:
    """(first, last) contact time when every contact falls within a fraction ``focus`` of the
    run (a few impacts after the pulse), else None."""
    t = history.time
    touching = np.flatnonzero(history.normal_force.max(axis=1) > 0)
    if touching.size == 0:
        return None
    first, last = float(t[touching[0]]), float(t[touching[-1]])
    return (first, last) if last - first < focus * (t[-1] - t[0]) else None


def plot_gaps(history: SimulationResult, *, clearance: float | None = None,
              zoom_revolutions: float = 3.0, title: str = "") -> Figure:
    """Every blade's tip gap vs time (mm), one line per blade coloured by blade index.

    Top: the whole run; below it a detail where single blades can be told apart: the
    contact period when every contact falls within a fifth of the run (impacts after the
    pulse), otherwise the last ``zoom_revolutions`` rotor revolutions when the run lasts more
    than twice that long. ``clearance`` (m), when given, is drawn as the gap at rest.
    """
    t = history.time
    n = history.n_blades
    colors = mpl.colormaps["viridis"](np.linspace(0, 1, n))
    window = zoom_revolutions * 2 * np.pi / history.omega if history.omega > 0 else np.inf
    panels = [("", slice(None))]
    period = _contact_period(history, 0.2)
    if period is not None:
        pad = max(0.2 * (period[1] - period[0]), 0.5 * window / zoom_revolutions)
        panels.append(("contact period", (t >= period[0] - pad) & (t <= period[1] + pad)))
    elif t[-1] - t[0] > 2 * window:
        panels.append((f"last {zoom_revolutions:g} revolutions", t >= t[-1] - window))
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 2.0 + 1.5 * len(panels))
        axes = np.atleast_1d(fig.subplots(len(panels), 1))
        for ax, (label, sel) in zip(axes, panels, strict=True):
            for j in range(n):
                ax.plot(t[sel], 1e3 * history.gap[sel, j], color=colors[j], lw=0.5)
            ax.axhline(0.0, color="k", lw=0.8)
            if clearance is not None:
                ax.axhline(1e3 * clearance, color="0.4", lw=0.8, ls="--",
                           label="clearance at rest")
            ax.set_xlim(t[sel][0], t[sel][-1])
            ax.set_ylabel("blade-tip gap (mm)")
            if label:
                ax.set_title(label)
        axes[-1].set_xlabel("time (s)")
        if clearance is not None:
            axes[0].legend(loc="upper right")
        # one colour per blade: a discrete colour bar with integer ticks
        sm = mpl.cm.ScalarMappable(norm=mpl.colors.BoundaryNorm(np.arange(0.5, n + 1), n),
                                   cmap=mpl.colors.ListedColormap(colors))
        bar = fig.colorbar(sm, ax=list(axes), label="blade", pad=0.01, aspect=20 * len(panels))
        bar.set_ticks(sorted({1, *range(5, n + 1, 5), n}))
        axes[0].set_title(title or f"{_history_title(history)}: gaps of the {n} blades")
    return fig


def _max_pool(values: np.ndarray, bins: int) -> np.ndarray:
    """(n, m) -> (min(n, bins), m): the largest value of each of ``bins`` consecutive time
    windows, so that short impacts stay visible once the image is downsampled for display."""
    n = values.shape[0]
    if n <= bins:
        return values
    edges = np.linspace(0, n, bins + 1).astype(int)
    return np.maximum.reduceat(values, edges[:-1], axis=0)


def _force_window(history: SimulationResult, focus: float) -> tuple[np.ndarray, str]:
    """(time selection, title note) of the force plots: the whole run, or the contact period
    when every contact falls within a fraction ``focus`` of the run."""
    t, f = history.time, history.normal_force
    note = "" if f.max() > 0 else " (no contact)"
    period = _contact_period(history, focus)
    if period is None:
        return np.ones(t.shape, bool), note
    first, last = period
    pad = 0.1 * (last - first) + 2 * (t[1] - t[0])
    sel = (t >= max(t[0], first - pad)) & (t <= min(t[-1], last + pad))
    return sel, f" (all contact within {first:.3g} to {last:.3g} s)"


def _force_unit(largest: float) -> tuple[float, str]:
    """(factor, unit) that put forces up to ``largest`` newtons in plain numbers: N below
    10 kN, kN below 10 MN, else MN; the axis labels carry the unit, never an offset ("1e5")."""
    if largest >= 1e7:
        return 1e-6, "MN"
    if largest >= 1e4:
        return 1e-3, "kN"
    return 1.0, "N"


def _plain(axis) -> None:
    """Tick labels of ``axis`` in plain numbers: no offset, no scientific notation."""
    formatter = mpl.ticker.ScalarFormatter(useOffset=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)


def _force_figure(history: SimulationResult, force: np.ndarray, *, total: str, largest: str,
                  title: str, columns: int, focus: float):
    """The force plots' layout: the sum over blades vs time (top) and a blade-by-time map of
    each window's largest force (bottom), both in the unit :func:`_force_unit` picks for the
    sum (``total`` and ``largest`` are the labels without it). Returns (figure, top axes,
    (factor, unit))."""
    sel, note = _force_window(history, focus)
    t, f = history.time[sel], force[sel]
    factor, unit = _force_unit(float(f.sum(axis=1).max()) if f.size else 0.0)
    f = factor * f
    fig = _figure(7.0, 4.6)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(1, 1.3))
    top.plot(t, f.sum(axis=1), color="k")
    top.set_ylabel(f"{total} ({unit})")
    top.set_xlim(t[0], t[-1])
    top.set_ylim(bottom=0.0)
    _plain(top.yaxis)
    n = history.n_blades
    vmax = float(f.max()) if f.max() > 0 else 1.0
    image = bottom.imshow(_max_pool(f, columns).T, aspect="auto", origin="lower",
                          interpolation="nearest", extent=(t[0], t[-1], 0.5, n + 0.5),
                          cmap="magma_r", norm=mpl.colors.PowerNorm(0.5, 0.0, vmax))
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("blade")
    bottom.set_yticks(_blade_ticks(n))
    cbar = fig.colorbar(image, ax=bottom, label=f"{largest} ({unit})", pad=0.01, aspect=20)
    _plain(cbar.ax.yaxis)
    top.set_title(f"{title}{note}")
    return fig, top, (factor, unit)


def _blade_ticks(n: int) -> list[int]:
    return sorted({1, *range(5, n + 1, 5), n})


def plot_contact_forces(history: SimulationResult, *, title: str = "",
                        columns: int = 800, focus: float = 0.2) -> Figure:
    """Contact forces: the sum over blades vs time, and a blade-by-time map of each force.

    The map shows, for each of ``columns`` time windows, the largest force of the window
    (square-root colour scale, so that light impacts show beside heavy ones). When every
    contact falls within a fraction ``focus`` of the run (a few impacts after the pulse), the
    time axis is narrowed to that period. Forces are in N, kN or MN as their size asks
    (:func:`_force_unit`), the unit in the labels: the axes carry no "1e5" offset.
    """
    with mpl.rc_context(_STYLE):
        fig, _, _ = _force_figure(history, history.normal_force, total="total normal force",
                                  largest="largest normal force",
                                  title=title or f"{_history_title(history)}: contact forces",
                                  columns=columns, focus=focus)
    return fig


def plot_friction_forces(history: SimulationResult, *, tip_radius: float | None = None,
                         title: str = "", columns: int = 800, focus: float = 0.2) -> Figure:
    """Friction forces: the tangential contact force F_t = mu F_n of each blade (pure sliding:
    it drags the casing forward and brakes the blade, contact/results.py), summed over the
    blades vs time (top) and as a blade-by-time map of each window's largest force (bottom),
    laid out as :func:`plot_contact_forces`.

    ``tip_radius`` (m), when given, adds the braking torque on the disk, R_b sum_j F_t,j
    (N m, or kN m and MN m with the forces' unit), as a second scale of the top panel. The
    dashed line is the total's mean over the time shown.
    """
    mu = history.friction
    with mpl.rc_context(_STYLE):
        fig, top, (_, unit) = _force_figure(
            history, history.tangential_force, total=r"total friction $\mu \Sigma F_n$",
            largest="largest friction force",
            title=title or rf"{_history_title(history)}: friction, $\mu$ = {mu:g}",
            columns=columns, focus=focus)
        total = top.lines[0].get_ydata()
        mean = float(np.mean(total))
        note = f"{mean:.3g} {unit}" + (f", a braking torque of {tip_radius * mean:.3g} {unit} m"
                                       if tip_radius is not None and tip_radius > 0 else "")
        top.axhline(mean, color=MOTION_COLORS["divergent"], lw=0.8, ls="--", label="mean")
        # said in the title: a legend would sit on the curve
        top.set_title(f"{top.get_title()}\nmean over the time shown (dashed): {note}")
        if tip_radius is not None and tip_radius > 0:
            top.tick_params(axis="y", right=False)
            torque = top.secondary_yaxis("right", functions=(lambda f: tip_radius * f,
                                                              lambda m: m / tip_radius))
            torque.set_ylabel(f"braking torque ({unit} m)")
            torque.tick_params(direction="in")
            _plain(torque.yaxis)
    return fig


def _min_pool(values: np.ndarray, bins: int) -> np.ndarray:
    """(n, m) -> (min(n, bins), m): the smallest value of each of ``bins`` consecutive time
    windows, so that a contact (a zero gap) stays visible once the image is downsampled."""
    n = values.shape[0]
    if n <= bins:
        return values
    edges = np.linspace(0, n, bins + 1).astype(int)
    return np.minimum.reduceat(values, edges[:-1], axis=0)


def _detail_window(history: SimulationResult, zoom_revolutions: float):
    """(label, selection) of the gap plots' detail: the contact period when every contact
    falls within a fifth of the run, else the last ``zoom_revolutions`` revolutions when the
    run lasts more than twice that long, else None."""
    t = history.time
    window = zoom_revolutions * 2 * np.pi / history.omega if history.omega > 0 else np.inf
    period = _contact_period(history, 0.2)
    if period is not None:
        pad = max(0.2 * (period[1] - period[0]), 0.5 * window / zoom_revolutions)
        return "contact period", (t >= period[0] - pad) & (t <= period[1] + pad)
    if t[-1] - t[0] > 2 * window:
        return f"last {zoom_revolutions:g} revolutions", t >= t[-1] - window
    return None


def plot_gap_heatmap(history: SimulationResult, *, clearance: float | None = None,
                     zoom_revolutions: float = 3.0, columns: int = 1000,
                     title: str = "") -> Figure:
    """Every blade's tip gap (mm) as a blade-by-time map, so that 22 blades can be told apart.

    Top: the whole run, each of ``columns`` time windows showing its smallest gap (a contact
    stays visible once downsampled). Below it, when the run is long enough, the detail of
    :func:`plot_gaps` (the contact period, or the last ``zoom_revolutions`` revolutions) as a
    map at full time resolution. Last, the gap of the blade most often in contact (over the
    detail, else over the run) as a curve. Colour: a diverging map centred at zero, black at
    contact (gap 0), warm for an open gap, blue for a penetration (gap < 0), symmetric limits
    +-max |gap| on a sign-preserving square-root scale (small gaps stand off the contact's
    black); blades are numbered 1 to N. ``clearance`` (m), when given, is drawn on the curve
    as the gap at rest.
    """
    t = history.time
    n = history.n_blades
    gap = 1e3 * history.gap
    top_value = float(np.abs(gap).max()) or 1.0
    # sign-preserving square root: a gap of a few per cent of the largest already stands off
    # the contact's black
    norm = mpl.colors.FuncNorm((lambda g: np.sign(g) * np.sqrt(np.abs(g)),
                                lambda v: np.sign(v) * v**2), -top_value, top_value)
    cmap = mpl.colormaps["berlin"]
    detail = _detail_window(history, zoom_revolutions)
    with mpl.rc_context(_STYLE):
        if detail is None:
            fig = _figure(7.0, 4.4)
            axes = fig.subplots(2, 1, height_ratios=(1, 0.8))
            maps = [(axes[0], np.ones(t.shape, bool), _min_pool(gap, columns))]
            label, sel = "", np.ones(t.shape, bool)
        else:
            fig = _figure(7.0, 6.2)
            axes = fig.subplots(3, 1, height_ratios=(1, 1, 0.8))
            label, sel = detail
            maps = [(axes[0], np.ones(t.shape, bool), _min_pool(gap, columns)),
                    (axes[1], sel, gap[sel])]
        for ax, rows, data in maps:
            ts = t[rows]
            image = ax.imshow(data.T, aspect="auto", origin="lower", interpolation="nearest",
                              extent=(ts[0], ts[-1], 0.5, n + 0.5), cmap=cmap, norm=norm)
            ax.set_ylabel("blade")
            ax.set_yticks(_blade_ticks(n))
            ax.set_xlabel("time (s)")
        bar = fig.colorbar(image, ax=[ax for ax, _, _ in maps], label="blade-tip gap (mm)",
                           pad=0.01, aspect=15 * len(maps))
        bar.ax.axhline(0.0, color="w", lw=0.8)
        # the colour bar spans the data (and a little of the penetration side, which says what
        # blue would mean); the map's colours keep the symmetric scale
        bar.ax.set_ylim(min(float(gap.min()), -0.1 * top_value), top_value)
        axes[0].set_title(title or f"{_history_title(history)}: gaps of the {n} blades"
                          + (" (smallest of each time window)" if len(t) > columns else ""))
        if detail is not None:
            axes[1].set_title(label)
        touching = (history.normal_force[sel] > 0).sum(axis=0)
        j = int(np.argmax(touching))  # the first of the most touching blades
        curve = axes[-1]
        curve.plot(t[sel], gap[sel, j], color="k", lw=0.7, label=f"blade {j + 1}")
        curve.axhline(0.0, color="0.3", lw=0.6)
        if clearance is not None:
            curve.axhline(1e3 * clearance, color="0.4", lw=0.8, ls="--",
                          label="clearance at rest")
        curve.set_xlim(t[sel][0], t[sel][-1])
        curve.set_ylabel("gap (mm)")
        curve.set_xlabel("time (s)")
        where = "over the detail" if detail is not None else "over the run"
        # said in the title: a legend would sit on the curve's peaks
        curve.set_title((f"blade {j + 1}, the one most often in contact {where}"
                         if touching[j] else f"blade {j + 1} (no contact {where})")
                        + ("; dashed: the clearance at rest" if clearance is not None else ""))
    return fig


def plot_interaction_diagram(*, omega_c: float, omega_bd: float, k: int,
                             sweep: SweepResult | None = None,
                             critical_speed_numerical: float | None = None,
                             speed_range: tuple[float, float] | None = None,
                             coincidences: Sequence = ()) -> Figure:
    """Wave speeds in the fixed frame vs rotation speed Omega (docs/model.md 1).

    Casing waves +- omega_c / k (horizontal), disk waves Omega +- omega_bd / k (slope 1), the
    crossing Omega_ct = (omega_c + omega_bd) / k marked; the swept speeds, when given, sit on
    the counter-rotating disk wave coloured by their motion.

    Parameters
    ----------
    omega_c, omega_bd : rad/s, frequencies of the retained casing and disk pairs.
    k : nodal diameter.
    sweep : the swept speeds and their motions.
    critical_speed_numerical : rad/s, the simulated critical speed, drawn when given.
    speed_range : (low, high) rad/s of the Omega axis; default: around Omega_ct and the sweep.
    coincidences : the structures' coincidences (rom.coincidence.Coincidence); those of the
        kind (wc + wd)/h other than k's are marked where the casing's h-wave, at wc/h, meets
        the disk's counter-rotating wave, labelled casing/disk nodal diameters.
    """
    ct = critical_speed(omega_c, omega_bd, k)
    if speed_range is None:
        lo, hi = 0.0, 1.6 * ct
        if sweep is not None:
            lo, hi = min(lo, sweep.omega.min()), max(hi, 1.1 * sweep.omega.max())
        speed_range = (lo, hi)
    w = np.linspace(*speed_range, 2)
    with mpl.rc_context(_STYLE):
        fig = _figure(6.0, 4.2)
        ax = fig.subplots()
        ax.plot(w, np.full(2, omega_c / k), color="k", lw=1.2,
                label=r"casing, forward $\omega_c/k$")
        ax.plot(w, np.full(2, -omega_c / k), color="k", lw=1.2, ls=":",
                label=r"casing, backward $-\omega_c/k$")
        ax.plot(w, w + omega_bd / k, color="0.45", lw=1.2, ls="--",
                label=r"disk, forward $\Omega + \omega_{bd}/k$")
        ax.plot(w, w - omega_bd / k, color="0.45", lw=1.2,
                label=r"disk, counter-rotating $\Omega - \omega_{bd}/k$")
        ax.plot([ct], [omega_c / k], marker="o", ms=9, mfc="none", mec="k", mew=1.5, ls="none",
                zorder=4)
        ax.axvline(ct, color="k", lw=0.6, ls="-.")
        # the label where it fits in the frame and clears the disk's wave, which rises
        # through the crossing: below right of it, or above left when the crossing is in the
        # right part of the axis (the label would run past the frame)
        right = ct < speed_range[0] + 0.6 * (speed_range[1] - speed_range[0])
        ax.annotate(rf"$\Omega_{{ct}}$ = {ct:.1f} rad/s", xy=(ct, omega_c / k),
                    xytext=(8, -12) if right else (-8, 10), textcoords="offset points",
                    ha="left" if right else "right", va="top" if right else "bottom",
                    bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none"},
                    zorder=5)
        if critical_speed_numerical is not None:
            ax.axvline(critical_speed_numerical, color=MOTION_COLORS["divergent"], lw=0.8,
                       ls="--", label=f"simulated critical speed {critical_speed_numerical:.1f}")
        others = [c for c in coincidences if c.kind == KINDS[0] and
                  not (c.casing_nd == k and c.disk_nd == k and c.disk_family == 1) and
                  speed_range[0] <= c.speed <= speed_range[1]]
        for c in others:
            y = c.casing_frequency / c.casing_nd
            ax.plot([c.speed], [y], marker="D", ms=4, mfc="white", mec="0.3", ls="none",
                    zorder=4)
            ax.annotate(f"{c.casing_nd}/{c.disk_nd}", xy=(c.speed, y), xytext=(0, 4),
                        textcoords="offset points", fontsize=6.5, ha="center", va="bottom")
        if others:
            ax.plot([], [], marker="D", ms=4, mfc="white", mec="0.3", ls="none",
                    label="other coincidences, casing/disk ND")
        if sweep is not None:
            for m in MOTIONS:
                sel = np.array([s == m for s in sweep.motion])
                if sel.any():
                    ax.scatter(sweep.omega[sel], sweep.omega[sel] - omega_bd / k, s=22,
                               color=MOTION_COLORS[m], zorder=3, edgecolors="k",
                               linewidths=0.4)
        ax.set_xlim(*speed_range)
        ax.set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        ax.set_ylabel("wave speed in the fixed frame (rad/s)")
        ax.set_title(f"interaction diagram, k = {k}")
        first = ax.legend(loc="upper left")
        if sweep is not None:
            ax.add_artist(first)
            _motion_legend(ax, sweep.motion, loc="lower right", bbox_to_anchor=(1.0, 0.1),
                           title="swept speeds")
    return fig


def _lookup(ks: np.ndarray, values: np.ndarray, k: int) -> float | None:
    hit = np.flatnonzero(np.asarray(ks) == k)
    return float(np.asarray(values)[hit[0]]) if hit.size else None


def _rpm_axis(ax) -> None:
    """rpm along the top of ``ax`` (whose x is the rotation speed in rad/s)."""
    ax.tick_params(axis="x", top=False)
    sec = ax.secondary_xaxis("top", functions=(lambda w: w * 30 / np.pi,
                                               lambda r: r * np.pi / 30))
    sec.set_xlabel("rotation speed (rpm)")
    sec.tick_params(direction="in")


def _hz_axis(ax) -> None:
    """Hz on the right of ``ax`` (whose y is rad/s)."""
    ax.tick_params(axis="y", right=False)
    sec = ax.secondary_yaxis("right", functions=(lambda w: w / (2 * np.pi),
                                                 lambda f: 2 * np.pi * f))
    sec.set_ylabel("frequency (Hz)")
    sec.tick_params(direction="in")


def campbell_lines(*, omega_c: float, omega_bd: float, k: int, speeds: np.ndarray) -> dict:
    """The k-nodal-diameter frequency lines of the Campbell diagram (rad/s) at ``speeds``
    (docs/model.md 1; Omega > 0 counter-clockwise, "forward" = in the rotation's direction).

    Fixed frame: the casing (which does not turn) at omega_c; the disk's forward wave at
    omega_bd + k Omega and its backward wave at |k Omega - omega_bd|. Rotating frame: the disk
    at omega_bd; the casing's backward wave at omega_c + k Omega and its forward wave at
    |omega_c - k Omega|. The disk's backward wave meets the casing's forward wave where
    k Omega - omega_bd = omega_c, in both frames at Omega_ct = (omega_c + omega_bd) / k.
    """
    w = np.asarray(speeds, float)
    return {"fixed": {"casing": np.full(w.shape, omega_c), "disk forward": omega_bd + k * w,
                      "disk backward": np.abs(k * w - omega_bd)},
            "rotating": {"disk": np.full(w.shape, omega_bd), "casing backward": omega_c + k * w,
                         "casing forward": np.abs(omega_c - k * w)}}


_CASING_COLOR, _DISK_COLOR = "#1b4f8a", "#b35806"


def plot_campbell(*, casing_ks: np.ndarray, casing_frequencies: np.ndarray,
                  disk_ks: np.ndarray, disk_frequencies: np.ndarray, k: int,
                  n_blades: int | None = None, speed_range: tuple[float, float] | None = None,
                  sweep_range: tuple[float, float] | None = None,
                  critical_speed_numerical: float | None = None, neighbours: int = 1,
                  engine_orders: int | None = None, coincidences: Sequence = ()) -> Figure:
    """Campbell diagram: frequencies (rad/s, Hz on the right) against the rotation speed, in
    the fixed frame (left) and in the disk's rotating frame (right), lines of
    :func:`campbell_lines`.

    The retained k in full lines; the nodal diameters k - ``neighbours`` .. k + ``neighbours``
    that both structures have in lighter lines with their own crossings (a small circle). The
    engine orders EO n = n Omega, n = 1 .. ``engine_orders`` (default N, else 2k), in light
    grey, EO k darker, each numbered where it leaves the frame; where numbers would overlap,
    EO k and then the lowest orders keep theirs (:func:`_thin_labels`, on the final layout).
    The crossing of the disk's backward wave with the casing's forward wave,
    Omega_ct = (omega_c + omega_bd) / k, is circled in both frames; ``sweep_range`` (rad/s) is
    shaded and ``critical_speed_numerical`` drawn when given.

    Frequencies are the lowest pair's of each nodal diameter, without centrifugal stiffening.
    A dotted stretch of an |...| line is a wave that travels against the rotation in that frame.
    """
    omega_c = _lookup(casing_ks, casing_frequencies, k)
    omega_bd = _lookup(disk_ks, disk_frequencies, k)
    if omega_c is None or omega_bd is None:
        raise ValueError(f"plot_campbell: nodal diameter {k} missing from the frequency tables")
    ct = critical_speed(omega_c, omega_bd, k)
    if speed_range is None:
        hi = 1.25 * max(ct, sweep_range[1] if sweep_range else 0.0)
        speed_range = (0.0, hi)
    orders = engine_orders or (n_blades or 2 * k)
    w = np.linspace(*speed_range, 801)
    others = [kk for kk in range(k - neighbours, k + neighbours + 1)
              if kk != k and kk > 0 and _lookup(casing_ks, casing_frequencies, kk) is not None
              and _lookup(disk_ks, disk_frequencies, kk) is not None]
    # the retained k's lines set the frequency range
    lines = campbell_lines(omega_c=omega_c, omega_bd=omega_bd, k=k, speeds=w)
    top = 1.1 * max(max(v.max() for v in lines[frame].values()) for frame in lines)
    styles = {"casing": (_CASING_COLOR, "-"), "casing forward": (_CASING_COLOR, "-"),
              "casing backward": (_CASING_COLOR, "--"), "disk": (_DISK_COLOR, "-"),
              "disk forward": (_DISK_COLOR, "--"), "disk backward": (_DISK_COLOR, "-")}
    names = {"casing": r"casing $\omega_c$",
             "disk forward": r"disk forward $\omega_{bd} + k\Omega$",
             "disk backward": r"disk backward $|k\Omega - \omega_{bd}|$",
             "disk": r"disk $\omega_{bd}$",
             "casing backward": r"casing backward $\omega_c + k\Omega$",
             "casing forward": r"casing forward $|\omega_c - k\Omega|$"}
    with mpl.rc_context(_STYLE):
        fig = _figure(7.6, 4.6)
        axes = fig.subplots(1, 2, sharey=True)
        order_labels = []  # (axes, priority, annotation): thinned once the layout is set
        for ax, frame in zip(axes, ("fixed", "rotating"), strict=True):
            for n in range(1, orders + 1):
                strong = n == k
                ax.plot(w, n * w, color="0.35" if strong else "0.82",
                        lw=0.9 if strong else 0.45, ls="-." if strong else "-", zorder=1,
                        label=f"engine order {k}" if strong else None)
                # the order's number inside the frame where its line leaves it (top or right
                # edge)
                x_end = min(speed_range[1], top / n)
                edge = "top" if x_end < speed_range[1] else "right"
                label = ax.annotate(f"{n}", xy=(x_end, n * x_end),
                                    xytext=(-1, -1) if edge == "top" else (-2, -1),
                                    textcoords="offset points", fontsize=6.5,
                                    color="0.2" if strong else "0.5",
                                    ha="right" if edge == "right" else "center", va="top",
                                    gid="engine-order", zorder=6,
                                    bbox={"boxstyle": "square,pad=0.05", "fc": "white",
                                          "ec": "none", "alpha": 0.75})
                # EO k first, then the low orders (which the disk's lowest families meet)
                order_labels.append((ax, (not strong, n), label))
            for kk in others:
                other = campbell_lines(omega_c=_lookup(casing_ks, casing_frequencies, kk),
                                       omega_bd=_lookup(disk_ks, disk_frequencies, kk), k=kk,
                                       speeds=w)[frame]
                for name, values in other.items():
                    color, ls = styles[name]
                    ax.plot(w, values, color=color, ls=ls, lw=0.6, alpha=0.4, zorder=2)
                ck = (_lookup(casing_ks, casing_frequencies, kk)
                      + _lookup(disk_ks, disk_frequencies, kk)) / kk
                if speed_range[0] <= ck <= speed_range[1]:
                    y = (_lookup(casing_ks, casing_frequencies, kk) if frame == "fixed"
                         else _lookup(disk_ks, disk_frequencies, kk))
                    ax.plot([ck], [y], marker="o", ms=5, mfc="none", mec="0.4", mew=0.8,
                            ls="none", zorder=4)
                    ax.annotate(f"k={kk}", xy=(ck, y), xytext=(0, -5),
                                textcoords="offset points", fontsize=6.5, color="0.3",
                                ha="center", va="top")
            for name, values in lines[frame].items():
                color, ls = styles[name]
                if name.endswith(("backward", "forward")) and name in ("disk backward",
                                                                      "casing forward"):
                    # |x|: dotted where the wave travels against the rotation in this frame
                    sign = (k * w - omega_bd) if frame == "fixed" else (k * w - omega_c)
                    ax.plot(np.where(sign <= 0, w, np.nan), values, color=color, ls=":",
                            lw=1.2, zorder=3)
                    ax.plot(np.where(sign >= 0, w, np.nan), values, color=color, ls=ls,
                            lw=1.2, zorder=3, label=names[name])
                else:
                    ax.plot(w, values, color=color, ls=ls, lw=1.2, zorder=3, label=names[name])
            # the structures' other coincidences (rom.coincidence): the casing's wave at wc in
            # the fixed frame, the disk's family at wd in the rotating one
            # (those of the lowest families at k and its drawn neighbours are the circles)
            marks = [(c.speed, c.casing_frequency if frame == "fixed" else c.disk_frequency)
                     for c in coincidences if not (
                         c.first_order and c.disk_family == c.casing_family == 1 and
                         c.kind == KINDS[0] and c.casing_nd in (k, *others))]
            marks = [(x, y) for x, y in marks if y <= top and
                     speed_range[0] <= x <= speed_range[1]]
            if marks:
                ax.plot(*np.array(marks).T, marker="x", ms=4, color="0.25", mew=0.8, ls="none",
                        zorder=4, label="other coincidences (families, aliased diameters)")
            y = omega_c if frame == "fixed" else omega_bd
            ax.plot([ct], [y], marker="o", ms=9, mfc="none", mec="k", mew=1.4, ls="none",
                    zorder=5, label=rf"$\Omega_{{ct}}$ = {ct:.1f} rad/s")
            ax.axvline(ct, color="k", lw=0.5, ls="-.", zorder=1)
            if sweep_range is not None:
                ax.axvspan(*sweep_range, color="#f2e6c9", zorder=0, lw=0, label="swept speeds")
            if critical_speed_numerical is not None:
                ax.axvline(critical_speed_numerical, color=MOTION_COLORS["divergent"], lw=0.8,
                           ls="--",
                           label=f"simulated critical speed {critical_speed_numerical:.1f}")
            ax.set_xlim(*speed_range)
            ax.set_ylim(0.0, top)
            ax.set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        axes[0].set_ylabel("frequency (rad/s)")
        axes[0].set_title("fixed frame (casing at rest)")
        axes[1].set_title("rotating frame (disk at rest)")
        axes[1].tick_params(axis="y", labelleft=False)
        _hz_axis(axes[1])
        for ax in axes:
            _rpm_axis(ax)
        fig.suptitle(f"Campbell diagram, k = {k}" + (f" (light: k = "
                     f"{', '.join(map(str, others))}; grey: engine orders)" if others else ""))
        found = {}
        for ax in axes:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                found.setdefault(lab, h)
        found["dotted: the wave travels against the rotation in that frame"] = \
            mpl.lines.Line2D([], [], color="0.3", ls=":", lw=1.2)
        # columns: the fixed frame's lines, the rotating frame's, the marks
        blank = mpl.lines.Line2D([], [], ls="none")
        columns = [[names["casing"], names["disk forward"], names["disk backward"],
                    f"engine order {k}"],
                   [names["disk"], names["casing backward"], names["casing forward"],
                    rf"$\Omega_{{ct}}$ = {ct:.1f} rad/s"],
                   [lab for lab in found if lab not in names.values()
                    and not lab.startswith(("engine order", r"$\Omega_{ct}"))]]
        rows = max(len(c) for c in columns)
        handles, labels = [], []
        for col in columns:
            col = col + [""] * (rows - len(col))
            handles += [found.get(lab, blank) for lab in col]
            labels += col
        fig.legend(handles, labels, loc="outside lower center", ncols=3, handlelength=1.8,
                   columnspacing=1.0)
        _thin_labels(fig, order_labels)
    return fig


def _thin_labels(fig: Figure, labels: list, pad: float = 1.5) -> None:
    """Hide the labels that would overlap one already kept, in order of priority: ``labels``
    are (axes, priority, text) and are compared within their axes, on the figure's final
    layout, their boxes grown by ``pad`` points."""
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    grow = pad * fig.dpi / 72
    kept: dict = {}
    for ax, _, text in sorted(labels, key=lambda x: x[1]):
        box = text.get_window_extent(renderer).expanded(1.0, 1.0)
        box = mpl.transforms.Bbox.from_extents(box.x0 - grow, box.y0 - grow, box.x1 + grow,
                                               box.y1 + grow)
        if any(box.overlaps(other) for other in kept.get(ax, [])):
            text.set_visible(False)
        else:
            kept.setdefault(ax, []).append(box)


def zzenf_points(h_max: int, n_blades: int, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The engine-order zig-zag at ``speed``: harmonic h = 0 .. h_max excites the disk at
    h Omega in its rotating frame on nodal diameter fold(h) = min(h mod N, N - h mod N)
    (rom.bases.fold). Returns (nodal diameters, frequencies rad/s) in order of h."""
    h = np.arange(h_max + 1)
    return np.array([fold(int(x), n_blades) for x in h]), h * speed


def plot_zzenf(*, disk_ks: np.ndarray, disk_families: np.ndarray, n_blades: int, speed: float,
               casing_ks: np.ndarray | None = None,
               casing_frequencies: np.ndarray | None = None, k: int | None = None,
               speed_label: str = "", min_orders: int = 3) -> Figure:
    """ZZENF (SAFE) diagram in the disk's rotating frame: frequency (rad/s, Hz on the right)
    against nodal diameter 0 .. N/2.

    ``disk_families`` (len(disk_ks), f): the lowest f frequencies of each nodal diameter, one
    line per family (a 1D array: the lowest family only). The engine orders at ``speed``
    (rad/s) zig-zag across the nodal diameters (:func:`zzenf_points`): a crossing with a
    family is a resonance with a static excitation (an out-of-round casing) at that speed.
    The frequency axis holds the families and at least ``min_orders`` engine orders, so that
    the zig-zag shows even where the families lie below 2 Omega (the beam model's lowest
    family at Omega_ct); it runs up to the last order inside the frame. With the casing's
    lowest family (``casing_ks``, ``casing_frequencies``), its forward h-waves are drawn as
    the disk sees them at ``speed``, |omega_c(h) - h Omega| on nodal diameter fold(h) (filled:
    travelling against the rotation in the disk's frame); at Omega_ct the casing's k point
    lands on the disk's lowest family at k (docs/model.md 1).
    """
    fam = np.asarray(disk_families, float)
    if fam.ndim == 1:
        fam = fam[:, None]
    ks = np.asarray(disk_ks)
    half = n_blades / 2
    # the frame: the families, and at least ``min_orders`` engine orders whole; the zig-zag
    # stops at the last order inside it (every point drawn is in the frame)
    families_top = 1.08 * float(np.nanmax(fam))
    h_max = max(min_orders, int(families_top // speed)) if speed > 0 else 0
    top = max(families_top, 1.05 * h_max * speed)
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 4.8)
        ax = fig.subplots()
        nd, freq = zzenf_points(h_max, n_blades, speed)
        ax.plot(nd, freq, color="0.55", lw=0.7, zorder=1,
                label=rf"engine orders $h\Omega$ at $\Omega$ = {speed:.1f} rad/s, "
                      f"h = 1 to {h_max}")
        for h in range(1, h_max + 1):  # the orders' numbers at the zig-zag's corners, on
            # the side away from the line: left of a rising stretch, right of a folded one
            rising = h % n_blades < n_blades / 2
            ax.annotate(f"{h}", xy=(nd[h], freq[h]), xytext=(-3, 1) if rising else (3, 1),
                        textcoords="offset points", fontsize=6.5, color="0.45",
                        ha="right" if rising else "left", va="bottom")
        shades = ("#b35806", "#e08214", "#8c6bb1", "#4d9221", "#01665e")
        markers = ("o", "s", "^", "D", "v")
        for j in range(fam.shape[1]):
            ax.plot(ks, fam[:, j], marker=markers[j % 5], ms=4, color=shades[j % 5], lw=1.1,
                    zorder=3, label=f"disk, family {j + 1}" + (" (lowest)" if j == 0 else "")
                    if fam.shape[1] > 1 else "disk, lowest family (the only one given)")
            last = np.flatnonzero(np.isfinite(fam[:, j]))
            if last.size:
                ax.annotate(f"family {j + 1}", xy=(ks[last[-1]], fam[last[-1], j]),
                            xytext=(5, 0), textcoords="offset points", fontsize=7,
                            color=shades[j % 5], ha="left", va="center")
        if casing_ks is not None and casing_frequencies is not None:
            hs = np.asarray(casing_ks, int)
            seen = np.asarray(casing_frequencies, float) - hs * speed
            cnd = np.array([fold(int(h), n_blades) for h in hs])
            keep = (np.abs(seen) < top) & (hs > 0)
            ax.plot(cnd[keep], np.abs(seen[keep]), color=_CASING_COLOR, lw=0.6, ls="--",
                    zorder=2)
            back = keep & (seen < 0)
            fwd = keep & (seen >= 0)
            ax.plot(cnd[back], np.abs(seen[back]), ls="none", marker="D", ms=4.5,
                    color=_CASING_COLOR, zorder=4,
                    label=r"casing forward waves seen from the disk, $|\omega_c(h) - h\Omega|$"
                          "\n(filled: travelling backward in the disk's frame)")
            ax.plot(cnd[fwd], np.abs(seen[fwd]), ls="none", marker="D", ms=4.5, mfc="white",
                    color=_CASING_COLOR, zorder=4)
            if k is not None and k in hs and abs(seen[hs == k][0]) < top:
                ax.plot([fold(k, n_blades)], [abs(seen[hs == k][0])], marker="o", ms=10,
                        mfc="none", mec="k", mew=1.3, ls="none", zorder=5,
                        label=f"casing k = {k} wave\n"
                              r"(on the disk's lowest family at $\Omega_{ct}$)")
        if k is not None:
            ax.axvline(k, color=MOTION_COLORS["divergent"], lw=0.7, ls=":", zorder=0,
                       label=f"retained k = {k}")
        ax.axvline(half, color="0.6", lw=0.7, ls="-.", zorder=0)
        ax.set_xlim(-0.3, max(half + 0.5, float(ks.max()) + 1.3))  # room for the labels
        ax.set_ylim(0.0, top)
        ax.set_xticks(np.arange(0, int(half) + 1))
        ax.set_xlabel(f"nodal diameter (N = {n_blades} blades: 0 to N/2 = {half:g})")
        ax.set_ylabel("frequency in the disk's rotating frame (rad/s)")
        _hz_axis(ax)
        families = f"{fam.shape[1]} disk famil{'ies' if fam.shape[1] > 1 else 'y'}"
        ax.set_title(f"ZZENF diagram, {families}"
                     rf", engine orders at $\Omega$ = {speed:.1f} rad/s"
                     + (f" ({speed_label})" if speed_label else ""))
        fig.legend(loc="outside lower center", ncols=2, handlelength=1.8)
    return fig


def plot_nodal_diameter_diagram(*, casing_ks: np.ndarray, casing_frequencies: np.ndarray,
                                disk_ks: np.ndarray, disk_frequencies: np.ndarray,
                                k: int | None = None, n_blades: int | None = None) -> Figure:
    """Natural frequency (rad/s) vs nodal diameter for the casing and the bladed disk.

    ``k``, when given, marks the retained nodal diameter; ``n_blades`` draws the disk's
    N/2 limit.
    """
    with mpl.rc_context(_STYLE):
        fig = _figure(6.0, 4.0)
        ax = fig.subplots()
        ax.plot(casing_ks, casing_frequencies, "o-", color="k", ms=4, label="casing")
        ax.plot(disk_ks, disk_frequencies, "s--", color="0.45", ms=4, mfc="none",
                label="bladed disk")
        if k is not None:
            ax.axvline(k, color=MOTION_COLORS["divergent"], lw=0.8, ls=":",
                       label=f"retained k = {k}")
        if n_blades is not None:
            ax.axvline(n_blades / 2, color="0.6", lw=0.8, ls="-.", label=f"N/2 = {n_blades / 2:g}")
        values = np.concatenate([casing_frequencies, disk_frequencies])
        values = values[values > 0]
        if values.size and values.max() > 10 * values.min():  # the casing's k^2 growth
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(mpl.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(mpl.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
            ax.yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
        ax.set_xlabel("nodal diameter k")
        ax.set_ylabel(r"natural frequency $\omega$ (rad/s)")
        ticks = np.union1d(casing_ks, disk_ks)
        if n_blades is not None:
            ticks = np.union1d(ticks, [n_blades / 2])
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{t:g}" for t in ticks])
        ax.set_title("nodal-diameter diagram")
        ax.legend(loc="upper left")
    return fig


def plot_sweep(sweep: SweepResult, *, critical_speed_analytic: float | None = None,
               critical_speed_numerical: float | None = None,
               divergence_amplitude: float | None = None,
               coincidences: Sequence = ()) -> Figure:
    """The motion level and the rubbing vs Omega, by motion class: the largest radial
    amplitude over each run's tail (not the maximum, which the starting pulse sets) and the
    contact fraction. Verdicts flagged near a threshold are drawn hollow.

    Both axes are logarithmic, always: the tail amplitudes of one sweep span from a damped
    run's micrometres to the divergence threshold, and the contact fractions from a few steps
    of the starting pulse to every step, so that a linear axis would flatten one end or the
    other, and a rule that chose the scale by the data's range would draw two sweeps of the
    same machine differently. A zero (no motion left in the tail, no contact at all) has no
    place on a log axis: it is drawn as a downward triangle on the panel's floor, a third of
    its smallest positive value, and the legend says so.

    The critical speeds (rad/s) and the divergence threshold (m) are drawn when given (the
    threshold as a line when the amplitudes come within a tenth of it, else as a note); so
    are the structures' ``coincidences`` (rom.coincidence.Coincidence: dotted lines labelled
    casing/disk nodal diameters) and each interacting zone's leading modal-energy group
    (from ``sweep.tail_energy_nd``, contact.energy.zone_leaders).
    """
    order = np.argsort(sweep.omega, kind="stable")
    omega = sweep.omega[order]
    motion = [sweep.motion[i] for i in order]
    low = np.array([sweep.confidence[i] == "low" for i in order])
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 4.6)
        axes = fig.subplots(2, 1, sharex=True)
        panels = ((axes[0], 1e3 * sweep.tail_amplitude[order], "tail amplitude (mm)"),
                  (axes[1], 100 * sweep.contact_fraction[order], "contact (% of steps)"))
        zeros = False
        for ax, val, label in panels:
            positive = val[val > 0]
            floor = positive.min() / 3 if positive.size else 1e-6
            zero = ~(val > 0)
            zeros |= bool(zero.any())
            val = np.where(zero, floor, val)
            ax.set_yscale("log")
            ax.set_ymargin(0.18)  # room for the zones' labels under the lowest points
            ax.plot(omega, val, color="0.6", lw=0.7, zorder=1)
            for m in MOTIONS:
                for hollow in (False, True):
                    for at_floor in (False, True):
                        sel = (np.array([s == m for s in motion]) & (low == hollow)
                               & (zero == at_floor))
                        if sel.any():
                            ax.scatter(omega[sel], val[sel], s=24, marker="v" if at_floor
                                       else "o", color="white" if hollow else MOTION_COLORS[m],
                                       edgecolors=MOTION_COLORS[m] if hollow else "k",
                                       linewidths=1.0 if hollow else 0.4, zorder=3,
                                       clip_on=False)
            if zero.any():
                ax.set_ylim(bottom=floor / 1.6)
            if critical_speed_analytic is not None:
                ax.axvline(critical_speed_analytic, color="k", lw=0.7, ls="-.",
                           label=rf"analytic $\Omega_{{ct}}$ = {critical_speed_analytic:.1f}")
            if critical_speed_numerical is not None:
                ax.axvline(critical_speed_numerical, color=MOTION_COLORS["divergent"], lw=0.8,
                           ls="--", label=f"simulated {critical_speed_numerical:.1f}")
            ax.set_ylabel(label)
        lo, hi = float(omega.min()), float(omega.max())
        pad = 0.02 * (hi - lo)
        for c in coincidences:
            if lo - pad <= c.speed <= hi + pad:
                for ax in axes:
                    ax.axvline(c.speed, color="0.5", lw=0.5, ls=":", zorder=0)
                axes[0].annotate(f"{c.casing_nd}/{c.disk_nd}", xy=(c.speed, 1.0),
                                 xycoords=("data", "axes fraction"), xytext=(0, 2),
                                 textcoords="offset points", ha="center", va="bottom",
                                 fontsize=6.5, color="0.3")
        # each interacting zone: its leading modal-energy group, over its first speed
        for zone, lead in zone_leaders(motion, list(sweep.tail_energy_nd[order])):
            part, nd, share = lead[0]
            axes[1].annotate(f"{part} ND {nd} ({100 * share:.0f}%)",
                             xy=(omega[zone[0]], 0.04), xycoords=("data", "axes fraction"),
                             fontsize=7, ha="left", va="bottom", color="0.15",
                             bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none",
                                   "alpha": 0.8})
        amp = sweep.tail_amplitude
        extra = []
        if divergence_amplitude is not None and amp.max() > 0.1 * divergence_amplitude:
            axes[0].axhline(1e3 * divergence_amplitude, color="0.5", lw=0.6, ls=":",
                            label=f"divergence threshold {1e3 * divergence_amplitude:g} mm")
        elif divergence_amplitude is not None:  # far above the data: say it, keep the scale
            extra.append(mpl.lines.Line2D([], [], ls="none", label=(
                f"divergence threshold {1e3 * divergence_amplitude:g} mm (off scale)")))
        for ax in axes:
            _log_ticks(ax)
        axes[1].set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        _rpm_axis(axes[0])
        fig.suptitle(f"speed sweep, {len(sweep)} speeds"
                     + (" (hollow: near a threshold)" if low.any() else ""))
        # one legend below the panels, clear of the markers and of the threshold line
        handles = [mpl.lines.Line2D([], [], ls="none", marker="o", ms=5,
                                    color=MOTION_COLORS[m], label=m.replace("_", " "))
                   for m in MOTIONS if m in sweep.motion]
        handles += axes[0].get_legend_handles_labels()[0] + extra
        if zeros:
            handles.append(mpl.lines.Line2D([], [], ls="none", marker="v", ms=5, mfc="white",
                                            mec="k", label="zero (on the log axis's floor)"))
        fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4),
                   handlelength=1.6, columnspacing=1.2)
    return fig


def plot_energy_by_diameter(sweep: SweepResult, *, coincidences: Sequence = (),
                            floor: float = 0.03) -> Figure:
    """The tail's modal energy by structure and nodal diameter against the speed: one
    stacked bar per speed of each group's share of the run's total (casing above, disk
    below; contact.energy), the total (J) on top coloured by motion, and the structures'
    coincidences (rom.coincidence.Coincidence, ``coincidences``) within the swept speeds
    marked on the speed axis.
    A diameter under ``floor`` of the total at every speed goes into "other"."""
    order = np.argsort(sweep.omega, kind="stable")
    omega = sweep.omega[order]
    table = np.nan_to_num(sweep.tail_energy_nd[order])  # (s, 2, D + 1)
    total = table.sum(axis=(1, 2))
    share = table / np.where(total > 0, total, 1.0)[:, None, None]
    steps = np.diff(np.unique(omega))
    width = 0.8 * (steps.min() if steps.size else max(1.0, 0.02 * float(omega.max())))
    cmap = mpl.colormaps["tab20"]
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 6.2)
        top, *panels = fig.subplots(3, 1, sharex=True, height_ratios=(1, 2, 2))
        for m in MOTIONS:
            sel = np.array([sweep.motion[i] == m for i in order])
            if sel.any():
                top.scatter(omega[sel], total[sel], s=20, color=MOTION_COLORS[m],
                            edgecolors="k", linewidths=0.4, zorder=3,
                            label=m.replace("_", " "))
        top.plot(omega, total, color="0.6", lw=0.7, zorder=1)
        if (total > 0).any() and total.max() / total[total > 0].min() > 100:
            top.set_yscale("log")
        top.set_ylabel("tail energy (J)")
        top.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7,
                   handletextpad=0.2)
        for part, ax in enumerate(panels):
            keep = [nd for nd in range(share.shape[2]) if share[:, part, nd].max() >= floor]
            bottom = np.zeros(omega.size)
            for nd in keep:
                ax.bar(omega, 100 * share[:, part, nd], width, bottom=bottom,
                       color=cmap(nd % 20), edgecolor="k", linewidth=0.3, label=f"ND {nd}")
                bottom += 100 * share[:, part, nd]
            rest = 100 * share[:, part].sum(axis=1) - bottom
            if (rest > 0.05).any():
                ax.bar(omega, rest, width, bottom=bottom, color="0.85", edgecolor="k",
                       linewidth=0.3, label="other")
            ax.set_ylim(0, 100)
            ax.set_ylabel(f"{('casing', 'disk')[part]} (% of the total)")
            ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7,
                      handlelength=1.0)
        pad = 0.6 * width
        for c in coincidences:
            if not omega.min() - pad <= c.speed <= omega.max() + pad:
                continue
            first = c.kind == KINDS[0]
            for ax in (top, *panels):
                ax.axvline(c.speed, color="k" if first else "0.55", lw=0.6,
                           ls="-." if first else ":", zorder=0)
            if first:
                top.annotate(f"{c.casing_nd}/{c.disk_nd}", xy=(c.speed, 1.0),
                             xycoords=("data", "axes fraction"), xytext=(0, 2),
                             textcoords="offset points", ha="center", va="bottom",
                             fontsize=7)
        panels[-1].set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        fig.suptitle("modal energy over each run's tail, by nodal diameter")
    return fig


def plot_stress(sweep: SweepResult, *, yields: dict, max_rotation: float | None = None
                ) -> Figure:
    """The linear range against the speed, by motion class: the largest von Mises stress of
    the casing and of the disk (MPa) over each run (top left: mostly the starting pulse's)
    and over its tail (top right: the motion the verdict is about), with each structure's
    yield strength (``yields``: Pa by part); below, the same for the largest rotation (mrad)
    against ``max_rotation`` (rad) where the sweep has rotations. Above a limit, a linear
    elastic model with linear kinematics does not describe the run."""
    order = np.argsort(sweep.omega, kind="stable")
    omega = sweep.omega[order]
    motion = [sweep.motion[i] for i in order]
    parts = (("casing", "o", "0.2", "--"), ("disk", "s", "0.55", ":"))
    rows = [("stress", 1e-6, "MPa", yields)]
    if max_rotation is not None and np.isfinite(sweep.max_rotation_casing).any():
        rows.append(("rotation", 1e3, "mrad", dict.fromkeys(("casing", "disk"),
                                                            max_rotation)))
    with mpl.rc_context(_STYLE):
        fig = _figure(7.5, 2.6 + 2.4 * len(rows))
        axes = np.atleast_2d(fig.subplots(len(rows), 2, sharex=True))
        for (what, scale, unit, limits), pair in zip(rows, axes, strict=True):
            for ax, kind, label in ((pair[0], "max", "peak over the run"),
                                    (pair[1], "tail", "peak over the tail")):
                for part, marker, color, ls in parts:
                    val = getattr(sweep, f"{kind}_{what}_{part}")[order] * scale
                    ax.plot(omega, val, color=color, lw=0.8, zorder=1)
                    for m in MOTIONS:
                        sel = np.array([x == m for x in motion])
                        if sel.any():
                            ax.scatter(omega[sel], val[sel], s=22, marker=marker,
                                       color=MOTION_COLORS[m], edgecolors="k",
                                       linewidths=0.4, zorder=3)
                    ax.axhline(limits[part] * scale, color=color, lw=0.9, ls=ls, zorder=2)
                ax.set_title(f"{what}: {label}", fontsize=9)
                ax.set_ylim(bottom=0)
            pair[0].set_ylabel(f"{what} ({unit})")
        for ax in axes[-1]:
            ax.set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        fig.suptitle("the linear range: von Mises stress and rotation of each structure")
        handles = [mpl.lines.Line2D([], [], color=color, lw=0.8, marker=marker, ms=5,
                                    mfc="white", mec="k", label=f"{part}")
                   for part, marker, color, _ in parts]
        handles += [mpl.lines.Line2D([], [], color=color, lw=0.9, ls=ls,
                                     label=f"{part} yield {yields[part] / 1e6:.0f} MPa")
                    for part, _, color, ls in parts]
        if len(rows) > 1:
            handles[-2:] = [mpl.lines.Line2D(
                [], [], color=color, lw=0.9, ls=ls, label=f"{part}: yield "
                f"{yields[part] / 1e6:.0f} MPa, rotation {1e3 * max_rotation:.0f} mrad")
                for part, _, color, ls in parts]
        handles += [mpl.lines.Line2D([], [], ls="none", marker="o", ms=5,
                                     color=MOTION_COLORS[m], label=m.replace("_", " "))
                    for m in MOTIONS if m in sweep.motion]
        fig.legend(handles=handles, loc="outside lower center", ncols=4, handlelength=1.8,
                   columnspacing=1.2)
    return fig


def _cell_edges(values: np.ndarray) -> np.ndarray:
    """Edges of the cells around sorted ``values``: halfway between neighbours, and half a
    neighbour gap beyond the ends (a single value: +- 0.5)."""
    if values.size == 1:
        return np.array([values[0] - 0.5, values[0] + 0.5])
    mid = (values[1:] + values[:-1]) / 2
    return np.concatenate([[values[0] - (mid[0] - values[0])], mid,
                           [values[-1] + (values[-1] - mid[-1])]])


def _axis_values(values: Sequence) -> tuple[np.ndarray, list[str] | None]:
    """Positions of a varied key's values on an axis: the numbers themselves, or 0, 1, ...
    with their labels for strings and booleans."""
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=float), None
    return np.arange(len(values), dtype=float), [str(v).lower() if isinstance(v, bool)
                                                 else str(v) for v in values]


def _value_ticks(values: np.ndarray, most: int = 12) -> np.ndarray:
    """Ticks for a map's key at its values only (sorted, distinct): the first, then each value
    at least a ``most``-th of the span beyond the last one kept, and the last (which replaces
    a kept value too close to it)."""
    v = np.unique(np.asarray(values, float))
    if v.size <= 2:
        return v
    gap = (v[-1] - v[0]) / most
    kept = [v[0]]
    for x in v[1:-1]:
        if x - kept[-1] >= gap - 1e-12 * abs(gap):
            kept.append(x)
    if len(kept) > 1 and v[-1] - kept[-1] < gap - 1e-12 * abs(gap):
        kept.pop()
    return np.array([*kept, v[-1]])


def _tick_label(value) -> str:
    return str(value) if isinstance(value, int) else f"{value:g}"


def plot_study_map(rows: Sequence[dict], keys: Sequence[str], *, title: str = "") -> Figure:
    """A study's map in the paper's style: the rotation speed across, the first varied key
    up, each run a cell coloured by its motion (hatched: a verdict near a threshold) spanning
    halfway to its neighbours, the runs as dots (an adaptive map's refinement shows), and the
    analytic Omega_ct of each value of the key as a line over it. A second varied key (and
    any further) gives one panel per combination of its values.

    The key's axis has ticks at its values only (:func:`_value_ticks` thins them to about a
    dozen): an integer key such as ``disk.n_blades`` shows no 22.5, a friction coefficient no
    negative value; a string or boolean key is categorical, its values in order. The speed
    axis is in rad/s with rpm along the top.

    ``rows`` are summary.json "map" rows: the varied keys by their dotted names, ``omega``
    (rad/s), ``motion``, ``confidence`` and ``critical_speed_analytic`` (rad/s).
    """
    ykey, rest = keys[0], list(keys[1:])
    panels: dict[tuple, list[dict]] = {}
    for r in rows:
        panels.setdefault(tuple(r[k] for k in rest), []).append(r)
    yvalues = list(dict.fromkeys(r[ykey] for r in rows))
    ypos, ylabels = _axis_values(yvalues)
    order = np.argsort(ypos, kind="stable")
    ypos, yvalues = ypos[order], [yvalues[i] for i in order]
    yedges = _cell_edges(ypos)
    where = {v: i for i, v in enumerate(yvalues)}
    n = len(panels)
    cols = min(n, 3)
    nrows = -(-n // cols)
    motions_seen = set()
    with mpl.rc_context({**_STYLE, "hatch.linewidth": 0.6}):
        fig = _figure(max(6.4, 3.4 * cols + 0.6), 2.9 * nrows + 0.9)
        axes = np.atleast_1d(fig.subplots(nrows, cols, sharex=True, sharey=True,
                                          squeeze=False)).ravel()
        for ax, (pvalues, prow) in zip(axes, panels.items(), strict=False):
            ct_y, ct_x = [], []
            for value in yvalues:
                line = sorted((r for r in prow if r[ykey] == value), key=lambda r: r["omega"])
                if not line:
                    continue
                i = where[value]
                omega = np.array([r["omega"] for r in line])
                xedges = _cell_edges(omega)
                lo, hi = yedges[i], yedges[i + 1]
                pad = 0.04 * (hi - lo)
                for j, r in enumerate(line):
                    motions_seen.add(r["motion"])
                    ax.add_patch(mpl.patches.Rectangle(
                        (xedges[j], lo + pad), xedges[j + 1] - xedges[j], hi - lo - 2 * pad,
                        facecolor=MOTION_COLORS.get(r["motion"], "0.5"),
                        edgecolor=(1, 1, 1, 0.7), lw=0,
                        hatch="////" if r.get("confidence") == "low" else None, zorder=1))
                ax.scatter(omega, np.full(omega.shape, ypos[i]), s=3, color="k", lw=0,
                           zorder=2)
                ct = line[0].get("critical_speed_analytic")
                if ct is not None:
                    ct_x.append(ct)
                    ct_y.append(ypos[i])
            if ct_x:
                ax.plot(ct_x, ct_y, color="white", lw=2.6, zorder=3)
                ax.plot(ct_x, ct_y, color="k", lw=1.0, ls="--", marker="o", ms=2.5,
                        zorder=4, label=r"analytic $\Omega_{ct}$")
            ax.set_xlim(min(r["omega"] for r in rows) - 0.02 * _span(rows),
                        max(r["omega"] for r in rows) + 0.02 * _span(rows))
            ax.set_ylim(yedges[0], yedges[-1])
            if rest:
                ax.set_title(", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                                       for k, v in zip(rest, pvalues, strict=True)))
        for ax in axes[n:]:
            ax.set_visible(False)
        if ylabels is not None:  # categorical: every value, in order
            ticks, labels = ypos, [ylabels[i] for i in order]
        else:
            ticks = _value_ticks(ypos)
            labels = [_tick_label(next(v for v in yvalues if float(v) == t)) for t in ticks]
        for ax in axes[:n]:
            ax.set_yticks(ticks, labels)
            ax.yaxis.set_minor_locator(mpl.ticker.NullLocator())
        for ax in axes[(nrows - 1) * cols:n]:
            ax.set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        for ax in axes[:min(cols, n)]:  # the speed in rpm along the top row
            _rpm_axis(ax)
        for ax in axes[:n:cols]:
            ax.set_ylabel(ykey)
        handles = [mpl.patches.Patch(color=MOTION_COLORS[m], label=m.replace("_", " "))
                   for m in MOTIONS if m in motions_seen]
        if any(r.get("confidence") == "low" for r in rows):
            handles.append(mpl.patches.Patch(facecolor="white", edgecolor="0.3",
                                             hatch="////", label="near a threshold"))
        handles.append(mpl.lines.Line2D([], [], color="k", ls="--", marker="o", ms=2.5,
                                        label=r"analytic $\Omega_{ct}$"))
        handles.append(mpl.lines.Line2D([], [], ls="none", marker="o", ms=2, color="k",
                                        label="runs"))
        fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4),
                   handlelength=1.6, columnspacing=1.2)
        fig.suptitle(title or f"map over {', '.join(keys)}, {len(rows)} runs")
    return fig


def _span(rows: Sequence[dict]) -> float:
    omega = [r["omega"] for r in rows]
    return max(max(omega) - min(omega), 1e-9)
