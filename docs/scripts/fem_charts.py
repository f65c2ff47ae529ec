"""Charts of the 2D model's benchmark (bench/fem.py): speed against accuracy, convergence.

Reads a bench JSON and writes docs/<prefix>speed-accuracy.png and docs/<prefix>convergence.png;
prints the table of docs/fem.md. With critical speeds in the JSON (the twin's), the
speed-against-accuracy chart gains a row: the error of Omega_ct (k = 3, 4, 5, the worst)
against the modes stage's cost.

    .venv/bin/python docs/scripts/fem_charts.py docs/data/fem-twin-bench.json fem-twin-
    .venv/bin/python docs/scripts/fem_charts.py docs/fem-bench.json fem-      # the annulus
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DOCS = Path(__file__).resolve().parents[1]
TARGET = 0.005  # the 0.5% accuracy asked of the default mesh on the retained pairs
STYLE = {1: dict(color="tab:orange", marker="s"), 2: dict(color="tab:blue", marker="o")}


def _rows(data, order):
    rows = [r for r in data["convergence"]["rows"] if r["order"] == order and not r["reference"]]
    return sorted(rows, key=lambda r: -r["scale"])


def speed_accuracy(data, path: Path) -> None:
    with_ct = "critical_speed_error" in data["convergence"]["rows"][0]
    fig, axes = plt.subplots(3 if with_ct else 2, 2, figsize=(10, 11 if with_ct else 7.5),
                             constrained_layout=True)
    default_scale = 1.0
    if with_ct:
        _critical_speed_row(data, axes[2], default_scale)
    for i, name in enumerate(("disk", "casing")):
        for order in (1, 2):
            rows = _rows(data, order)
            err = np.array([max(r[name]["error"], 1e-12) for r in rows])
            t = np.array([r[name]["sector_seconds"] for r in rows])
            nd = np.array([r[name]["sector_dofs"] for r in rows])
            st = STYLE[order]
            axes[i, 0].loglog(t, err, "-", label=f"P{order} sector (all k)", **st)
            axes[i, 1].loglog(nd, err, "-", label=f"P{order} sector mesh", **st)
            full = [r for r in rows if "full_seconds" in r[name]]
            if full:
                ef = np.array([max(r[name]["error"], 1e-12) for r in full])
                axes[i, 0].loglog([r[name]["full_seconds"] for r in full], ef, "--",
                                  mfc="none", label=f"P{order} full annulus", **st)
                axes[i, 1].loglog([r[name]["full_dofs"] for r in full], ef, "--", mfc="none",
                                  label=f"P{order} full annulus", **st)
            for r in rows:
                if order == 2 and r["scale"] == default_scale:
                    for j, x in enumerate((r[name]["sector_seconds"], r[name]["sector_dofs"])):
                        axes[i, j].plot(x, max(r[name]["error"], 1e-12), "*", ms=16,
                                        color="tab:red", zorder=5,
                                        label="default mesh" if j == 0 else None)
        for j in range(2):
            ax = axes[i, j]
            ax.axhline(TARGET, color="gray", lw=0.8, ls=":")
            ax.text(ax.get_xlim()[0], TARGET * 1.15, " 0.5%", color="gray", fontsize=8)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylabel(f"{name}: relative error of omega (k = {data['convergence']['k']})")
        axes[i, 0].set_xlabel("wall time of the frequency table (assembly + solves), s")
        axes[i, 1].set_xlabel("dofs of the mesh solved (sector, or full annulus)")
        axes[i, 0].legend(fontsize=8)
    fig.suptitle("2D model: frequency error against a fine P2 mesh versus cost "
                 f"({data['case']}, mesh scaled)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _critical_speed_row(data, axes, default_scale) -> None:
    """Omega_ct's worst error (k = 3, 4, 5) against the modes' cost (disk + casing tables)."""
    for order in (1, 2):
        rows = _rows(data, order)
        err = np.array([max(r["critical_speed_error"], 1e-12) for r in rows])
        t = np.array([r["disk"]["sector_seconds"] + r["casing"]["sector_seconds"] for r in rows])
        nd = np.array([r["disk"]["sector_dofs"] for r in rows])
        axes[0].loglog(t, err, "-", label=f"P{order}", **STYLE[order])
        axes[1].loglog(nd, err, "-", label=f"P{order}", **STYLE[order])
        for r, x0, x1, e in zip(rows, t, nd, err, strict=True):
            axes[1].annotate(f"s={r['scale']:g}", (x1, e), fontsize=7, xytext=(3, 3),
                             textcoords="offset points")
            if order == 2 and r["scale"] == default_scale:
                for ax, x in zip(axes, (x0, x1), strict=True):
                    ax.plot(x, e, "*", ms=16, color="tab:red", zorder=5, label="default mesh")
    for ax in axes:
        ax.axhline(0.01, color="gray", lw=0.8, ls=":")
        ax.text(ax.get_xlim()[0], 0.0115, " 1%", color="gray", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel("Omega_ct (k = 3, 4, 5): worst relative error")
        ax.legend(fontsize=8)
    axes[0].set_xlabel("wall time of both frequency tables (disk + casing), s")
    axes[1].set_xlabel("disk sector dofs")


def _slope(h, e):
    return np.polyfit(np.log(h), np.log(e), 1)[0]


def convergence(data, path: Path) -> dict:
    fem = data["fem"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    slopes = {}
    for ax, name, size in ((axes[0], "disk", fem["blade_mesh_size"]),
                           (axes[1], "casing", fem["casing_mesh_size"])):
        for order in (1, 2):
            rows = _rows(data, order)
            h = np.array([r["scale"] * size for r in rows])
            e = np.array([r[name]["error"] for r in rows])
            ok = e > 0
            # the rate is fitted on the three finest meshes (asymptotic range)
            fit = slice(-3, None)
            s = _slope(h[ok][fit], e[ok][fit])
            slopes[f"{name}_P{order}"] = float(s)
            ax.loglog(h[ok], e[ok], "-", label=f"P{order}: fitted slope {s:.2f}",
                      **STYLE[order])
        ax.set_xlabel(f"element size h ({'blade' if name == 'disk' else 'casing'}), m")
        ax.set_ylabel("relative error of omega (k = 4)")
        ax.set_title(name)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("2D model: mesh convergence of the retained pair's frequency "
                 "(reference: finest P2 mesh)")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return slopes


def table(data) -> str:
    lines = ["| order | scale | blade h (mm) | disk sector dofs | disk error | casing error | "
             "disk sector s | disk full s | sector vs full |",
             "|---|---|---|---|---|---|---|---|---|"]
    fem = data["fem"]
    for order in (1, 2):
        for r in _rows(data, order):
            d, c = r["disk"], r["casing"]
            full = f"{d['full_seconds']:.2f}" if "full_seconds" in d else "-"
            svf = f"{d['sector_vs_full']:.1e}" if "sector_vs_full" in d else "-"
            h = 1e3 * r["scale"] * fem["blade_mesh_size"]
            lines.append(f"| P{order} | {r['scale']:g} | {h:.2f} | {d['sector_dofs']} | "
                         f"{d['error']:.2e} | {c['error']:.2e} | "
                         f"{d['sector_seconds']:.2f} | {full} | {svf} |")
    return "\n".join(lines)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    src = Path(argv[0]) if argv else DOCS / "fem-bench.json"
    prefix = argv[1] if len(argv) > 1 else "fem-"
    data = json.loads(src.read_text())
    speed_accuracy(data, DOCS / f"{prefix}speed-accuracy.png")
    slopes = convergence(data, DOCS / f"{prefix}convergence.png")
    print(table(data))
    print(json.dumps(slopes, indent=1))
    w, s = data["whole_case"], data["sector_vs_full"]
    print(f"whole case {w['total_seconds']:.2f} s (mesh {w['mesh_seconds']:.2f}, modes "
          f"{w['modes_seconds']:.2f}, rom {w['rom_seconds']:.2f}), "
          f"peak {w['peak_rss_mib']:.0f} MiB")
    diff = np.max(np.abs(np.array(s["full_table"]) / np.array(s["table"]) - 1))
    print(f"disk sector {s['sector_seconds']:.3f} s, full {s['full_seconds']:.3f} s, "
          f"speed-up {s['speedup']:.1f}, max rel. difference {diff:.1e}")

if __name__ == "__main__":
    main()
