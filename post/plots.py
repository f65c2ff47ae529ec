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

__all__ = ["MOTION_COLORS", "figure_png", "plot_contact_forces", "plot_gaps",
           "plot_interaction_diagram", "plot_modal_coordinates", "plot_nodal_diameter_diagram",
           "plot_sweep"]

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


def _motion_legend(ax, motions: Sequence[str], **kw) -> None:
    handles = [mpl.lines.Line2D([], [], ls="none", marker="o", ms=5, color=MOTION_COLORS[m],
                                label=m.replace("_", " ")) for m in MOTIONS if m in motions]
    if handles:
        ax.legend(handles=handles, **kw)


def plot_modal_coordinates(history: SimulationResult, *, title: str = "") -> Figure:
    """The four modal coordinates vs time: casing q_c1, q_c2 (top), disk q_b1, q_b2 (bottom).

    The paper's layout: one panel per coordinate, black lines, shared time axis.
    """
    # mass-normalised coordinates: sqrt(kg) m (a displacement of alpha q metres at the
    # interface, alpha the pattern's peak per unit coordinate)
    labels = tuple(rf"${q}$ (kg$^{{1/2}}$ m)" for q in ("q_{c1}", "q_{c2}", "q_{b1}", "q_{b2}"))
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 4.6)
        axes = fig.subplots(2, 2, sharex=True)
        for i, ax in enumerate(axes.flat):
            ax.plot(history.time, history.q[:, i], color="k")
            ax.set_ylabel(labels[i])
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
            ax.set_xlim(history.time[0], history.time[-1])
        axes[0, 0].set_title("casing, mode 1")
        axes[0, 1].set_title("casing, mode 2")
        axes[1, 0].set_title("bladed disk, mode 1")
        axes[1, 1].set_title("bladed disk, mode 2")
        for ax in axes[1]:
            ax.set_xlabel("time (s)")
        fig.suptitle(title or _history_title(history))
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


def plot_contact_forces(history: SimulationResult, *, title: str = "",
                        columns: int = 800, focus: float = 0.2) -> Figure:
    """Contact forces: the sum over blades vs time, and a blade-by-time map of each force.

    The map shows, for each of ``columns`` time windows, the largest force of the window
    (square-root colour scale, so that light impacts show beside heavy ones). When every
    contact falls within a fraction ``focus`` of the run (a few impacts after the pulse), the
    time axis is narrowed to that period.
    """
    t, f = history.time, history.normal_force
    span = (t[0], t[-1])
    note = "" if f.max() > 0 else " (no contact)"
    period = _contact_period(history, focus)
    if period is not None:
        first, last = period
        pad = 0.1 * (last - first) + 2 * (t[1] - t[0])
        span = (max(t[0], first - pad), min(t[-1], last + pad))
        note = f" (all contact within {first:.3g} to {last:.3g} s)"
    sel = (t >= span[0]) & (t <= span[1])
    t, f = t[sel], f[sel]
    with mpl.rc_context(_STYLE):
        fig = _figure(7.0, 4.6)
        top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(1, 1.3))
        top.plot(t, f.sum(axis=1), color="k")
        top.set_ylabel("total normal force (N)")
        top.set_xlim(t[0], t[-1])
        top.set_ylim(bottom=0.0)
        top.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
        n = history.n_blades
        vmax = float(f.max()) if f.max() > 0 else 1.0
        image = bottom.imshow(_max_pool(f, columns).T, aspect="auto", origin="lower",
                              interpolation="nearest", extent=(t[0], t[-1], 0.5, n + 0.5),
                              cmap="magma_r", norm=mpl.colors.PowerNorm(0.5, 0.0, vmax))
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel("blade")
        cbar = fig.colorbar(image, ax=bottom, label="largest normal force (N)", pad=0.01,
                            aspect=20)
        cbar.formatter.set_powerlimits((-3, 4))
        top.set_title(title or f"{_history_title(history)}: contact forces{note}")
    return fig


def plot_interaction_diagram(*, omega_c: float, omega_bd: float, k: int,
                             sweep: SweepResult | None = None,
                             critical_speed_numerical: float | None = None,
                             speed_range: tuple[float, float] | None = None) -> Figure:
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
    """
    ct = (omega_c + omega_bd) / k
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
        ax.annotate(rf"$\Omega_{{ct}}$ = {ct:.1f} rad/s", xy=(ct, omega_c / k),
                    xytext=(8, -16), textcoords="offset points")
        if critical_speed_numerical is not None:
            ax.axvline(critical_speed_numerical, color=MOTION_COLORS["divergent"], lw=0.8,
                       ls="--", label=f"simulated critical speed {critical_speed_numerical:.1f}")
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
        ax.set_xticks(np.union1d(casing_ks, disk_ks).astype(int))
        ax.set_title("nodal-diameter diagram")
        ax.legend(loc="upper left")
    return fig


def plot_sweep(sweep: SweepResult, *, critical_speed_analytic: float | None = None,
               critical_speed_numerical: float | None = None,
               divergence_amplitude: float | None = None) -> Figure:
    """The motion level and the rubbing vs Omega, by motion class: the largest radial
    amplitude over each run's tail (not the maximum, which the starting pulse sets) and the
    contact fraction. Verdicts flagged near a threshold are drawn hollow.

    The critical speeds (rad/s) and the divergence threshold (m) are drawn when given (the
    threshold as a line when the amplitudes come within a tenth of it, else as a note).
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
        for ax, val, label in panels:
            ax.plot(omega, val, color="0.6", lw=0.7, zorder=1)
            for m in MOTIONS:
                for hollow in (False, True):
                    sel = np.array([s == m for s in motion]) & (low == hollow)
                    if sel.any():
                        ax.scatter(omega[sel], val[sel], s=24,
                                   color="white" if hollow else MOTION_COLORS[m],
                                   edgecolors=MOTION_COLORS[m] if hollow else "k",
                                   linewidths=1.0 if hollow else 0.4, zorder=3)
            if critical_speed_analytic is not None:
                ax.axvline(critical_speed_analytic, color="k", lw=0.7, ls="-.",
                           label=rf"analytic $\Omega_{{ct}}$ = {critical_speed_analytic:.1f}")
            if critical_speed_numerical is not None:
                ax.axvline(critical_speed_numerical, color=MOTION_COLORS["divergent"], lw=0.8,
                           ls="--", label=f"simulated {critical_speed_numerical:.1f}")
            positive = val[val > 0]
            if positive.size and positive.max() / positive.min() > 100:
                ax.set_yscale("log")
            ax.set_ylabel(label)
        amp = sweep.tail_amplitude
        if divergence_amplitude is not None and amp.max() > 0.1 * divergence_amplitude:
            axes[0].axhline(1e3 * divergence_amplitude, color="0.5", lw=0.6, ls=":",
                            label="divergence threshold")
        elif divergence_amplitude is not None:  # far above the data: say it, keep the scale
            axes[0].text(0.99, 0.95, f"divergence threshold {1e3 * divergence_amplitude:g} mm "
                         "(off scale)", transform=axes[0].transAxes, ha="right", va="top",
                         fontsize=8, color="0.35")
        axes[1].set_xlabel(r"rotation speed $\Omega$ (rad/s)")
        axes[0].set_title(f"speed sweep, {len(sweep)} speeds"
                          + (" (hollow: near a threshold)" if low.any() else ""))
        if critical_speed_analytic is not None or critical_speed_numerical is not None:
            axes[0].legend(loc="upper left")
        _motion_legend(axes[1], sweep.motion, loc="upper left")
    return fig
