"""Drawing of the 2D twin's laced disk (cases/paper-n22-k4-fem, docs/fem.md).

Writes docs/fem-twin-geometry.png.

Left: the full disk and casing meshes (the mesh stage's, from the case's [fem] sizes), triangle
edges drawn thin. Middle: one sector, turned shank-up, with its P2 mesh (each triangle edge
drawn through its mid-edge node), the hub (clamped), shank, lacing ring, blade and tip node
named. Right: zooms on the shank / ring joint (the ring is 0.38 mm thick), the ring at a cut
and the blade root, and the dimensions.

    .venv/bin/python docs/scripts/fem_twin_drawing.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from meshing.mesh import rotation  # noqa: E402
from modalrub.schema import load_case  # noqa: E402
from modalrub.stages import geometry  # noqa: E402
from modalrub.stages import mesh as mesh_stage  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4-fem"
OUT = ROOT / "docs" / "fem-twin-geometry.png"
MM = 1e3


def edges(mesh, turn=None):
    """(e, 2 or 3, 2) unique triangle edges (mm); P2 edges through their mid-edge node."""
    c = mesh.cells
    if c.shape[1] == 6:  # gmsh order: corners 0 1 2, mid-edges 01 12 20
        pairs = [(0, 3, 1), (1, 4, 2), (2, 5, 0)]
    else:
        pairs = [(0, 1), (1, 2), (2, 0)]
    e = np.concatenate([c[:, list(p)] for p in pairs])
    key = np.sort(e[:, [0, -1]], axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    pts = mesh.points if turn is None else mesh.points @ turn.T
    return pts[e[first]] * MM


def draw_mesh(ax, mesh, color, lw, turn=None):
    ax.add_collection(LineCollection(edges(mesh, turn), colors=color, linewidths=lw))


def circle(ax, r, **kw):
    t = np.linspace(0, 2 * np.pi, 1441)
    ax.plot(r * MM * np.cos(t), r * MM * np.sin(t), **kw)


def main():
    case = load_case(CASE)
    disk, casing = geometry(case)
    ds, df, cs, cf = mesh_stage.build(case)
    f = case.fem
    rh, rr, rt = disk.hub_radius, disk.root_radius, disk.tip_radius
    rring, tring, ts = disk.ring_radius, disk.ring_thickness, disk.shank_thickness
    # the shank's axis: the middle of the hub group (the shank's foot); the sector is drawn
    # turned so that this axis points up
    hub = ds.points[ds.groups["hub"]]
    mid = float(np.mean(np.arctan2(hub[:, 1], hub[:, 0])))
    turn = rotation(math.pi / 2 - mid)
    P = ds.points @ turn.T * MM  # turned sector nodes, mm
    groups = {k: P[v] for k, v in ds.groups.items()}

    fig = plt.figure(figsize=(16, 8.6))
    gs = fig.add_gridspec(4, 3, width_ratios=[1.0, 0.34, 0.62], height_ratios=[1, 1, 1, 1.15],
                          wspace=0.16, hspace=0.42, left=0.045, right=0.99, top=0.9,
                          bottom=0.06)
    ax0 = fig.add_subplot(gs[:, 0])
    ax1 = fig.add_subplot(gs[:, 1])
    zooms = [fig.add_subplot(gs[i, 2]) for i in range(3)]
    text_ax = fig.add_subplot(gs[3, 2])
    arrow = dict(arrowstyle="->", lw=0.8)

    # --- left: the full structure ----------------------------------------------------------
    draw_mesh(ax0, df, "tab:blue", 0.12)
    draw_mesh(ax0, cf, "tab:red", 0.2)
    circle(ax0, rh, color="k", lw=1.0, ls="--")
    ax0.plot(*(df.points[df.groups["tips"]] * MM).T, "o", color="k", ms=3)
    ax0.set_aspect("equal")
    lim = casing.outer_radius * MM * 1.04
    ax0.set_xlim(-lim, lim)
    ax0.set_ylim(-lim, lim)
    ax0.set_xlabel("x (mm)")
    ax0.set_ylabel("y (mm)")
    ax0.set_title(f"full disk ({disk.n_blades} sectors, {len(df.points)} nodes, "
                  f"{len(df.cells)} P2 triangles)\nand casing ({f.casing_sectors} sectors, "
                  f"{len(cf.points)} nodes, {len(cf.cells)} P2 triangles): mesh edges",
                  fontsize=10)
    ax0.annotate("casing ring (free)", (0, -casing.radius * MM), xytext=(-60, -300),
                 ha="center", fontsize=9, color="tab:red",
                 arrowprops=dict(arrowstyle="->", color="tab:red", lw=0.8))
    ax0.annotate("hub circle (shanks clamped)",
                 (rh * MM * math.cos(2.4), rh * MM * math.sin(2.4)), xytext=(-330, 330),
                 fontsize=9, arrowprops=arrow)
    ax0.annotate("lacing ring", (rring * MM * math.cos(-2.2), rring * MM * math.sin(-2.2)),
                 xytext=(-330, -330), fontsize=9, arrowprops=arrow)
    ax0.annotate("blade tips (contact points)", tuple(df.points[df.groups["tips"][5]] * MM),
                 xytext=(150, 420), fontsize=9, arrowprops=arrow)
    ax0.annotate("sector 0 (middle panel, turned)",
                 (0.5 * (rh + rr) * MM * math.cos(mid), 0.5 * (rh + rr) * MM * math.sin(mid)),
                 xytext=(110, -200), fontsize=9, arrowprops=arrow)

    # --- middle: one sector, P2 mesh, turned shank-up --------------------------------------
    draw_mesh(ax1, ds, "tab:blue", 0.3, turn)
    ax1.plot(*groups["hub"].T, "^", color="k", ms=5, ls="none")
    for name in ("left_cut", "right_cut"):
        ax1.plot(*groups[name].T, "s", color="tab:green", ms=5, mfc="none", ls="none")
    ax1.plot(*groups["tips"].T, "o", color="tab:red", ms=6, ls="none")
    # clamp hatching below the hub arc
    for x in np.linspace(-ts * MM * 0.7, ts * MM * 0.7, 7):
        ax1.plot([x, x - 3], [rh * MM - 0.3, rh * MM - 5], color="k", lw=0.8)
    t = np.linspace(math.pi / 2 - disk.sector_angle / 2, math.pi / 2 + disk.sector_angle / 2, 50)
    for r, style in ((rr, ":"), (rh, ":")):
        ax1.plot(r * MM * np.cos(t), r * MM * np.sin(t), color="0.55", lw=0.7, ls=style)
    ax1.set_aspect("equal")
    ax1.set_xlim(-45, 90)
    ax1.set_ylim(115, 490)
    ax1.set_xlabel("across the shank (mm)")
    ax1.set_ylabel("along the shank axis = radius (mm)")
    ax1.set_title(f"sector 0 ({len(ds.points)} nodes, {len(ds.cells)} P2 triangles)",
                  fontsize=10)
    ax1.annotate("hub:\nclamped", (0, rh * MM), xytext=(15, 128), fontsize=9,
                 arrowprops=arrow)
    ax1.annotate("shank", (ts * MM / 2, 190), xytext=(25, 190), fontsize=9, va="center",
                 arrowprops=arrow)
    ax1.annotate("lacing ring\n(cut to cut)", (-25, rring * MM), xytext=(-43, 225),
                 fontsize=9, arrowprops=arrow)
    ax1.annotate("root circle", (30, math.sqrt((rr * MM) ** 2 - 30**2)), xytext=(35, 250),
                 fontsize=9, arrowprops=arrow)
    ax1.annotate("blade", (25, 380), xytext=(50, 350), fontsize=9, arrowprops=arrow)
    tip = groups["tips"][0]
    ax1.annotate("tip node\n(R_b, 0)", tuple(tip), xytext=(tip[0] - 60, tip[1] - 6),
                 fontsize=9, va="center", arrowprops=arrow)

    # --- right: zooms ----------------------------------------------------------------------
    def zoom(ax, centre, half_w, half_h, title, lw=0.6):
        draw_mesh(ax, ds, "tab:blue", lw, turn)
        ax.plot(*groups["hub"].T, "^", color="k", ms=5, ls="none")
        for name in ("left_cut", "right_cut"):
            ax.plot(*groups[name].T, "s", color="tab:green", ms=5, mfc="none", ls="none")
        ax.set_xlim(centre[0] - half_w, centre[0] + half_w)
        ax.set_ylim(centre[1] - half_h, centre[1] + half_h)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7.5)
        ax.set_title(title, fontsize=9)
        x0, x1, y0, y1 = (centre[0] - half_w, centre[0] + half_w, centre[1] - half_h,
                          centre[1] + half_h)
        ax1.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="tab:purple", lw=0.8)
        ax1.text(x0 - 1, y1, str(zooms.index(ax) + 1), color="tab:purple", fontsize=9,
                 fontweight="bold", va="top", ha="right")
        for side in ("bottom", "top", "left", "right"):
            ax.spines[side].set_color("tab:purple")

    zoom(zooms[0], (0.0, rring * MM), 12.0, 3.0,
         f"1: shank / lacing-ring joint (ring {tring * MM:.2f} mm thick, "
         f"shank {ts * MM:.1f} mm wide)")
    zooms[0].annotate("ring", (-9, rring * MM), xytext=(-11.5, rring * MM + 1.6), fontsize=8,
                      arrowprops=arrow)
    zooms[0].annotate("shank", (0, rring * MM - 2), xytext=(5, rring * MM - 2.4), fontsize=8,
                      arrowprops=arrow)
    cut = groups["left_cut"]
    a = disk.sector_angle
    for sign in (1.0, -1.0):  # the neighbouring sectors, grey
        draw_mesh(zooms[1], ds, "0.6", 0.5, turn @ rotation(sign * a))
    zoom(zooms[1], tuple(cut.mean(axis=0)), 3.0, 0.75,
         "2: the ring at a cut: one P2 element across; cut nodes [] tie\nsector 0 (blue) to "
         "its neighbour (grey)")
    root = rr * MM
    zoom(zooms[2], (1.0, root), 14.0, 7.0, "3: shank top into the blade root (graded corners)",
         lw=0.45)
    zooms[1].set_xlabel("mm", fontsize=8)

    text_ax.axis("off")
    dims = "\n".join([
        "dimensions (cases/paper-n22-k4-fem [disk], [casing])",
        f"  hub radius (clamped)     {rh * MM:7.1f} mm",
        f"  shank thickness          {ts * MM:7.2f} mm",
        f"  lacing ring, mean radius {rring * MM:7.1f} mm",
        f"  lacing ring, thickness   {tring * MM:7.2f} mm",
        f"  root radius R_b - L      {rr * MM:7.1f} mm",
        f"  tip radius R_b           {rt * MM:7.1f} mm",
        f"  blade thickness h_b      {disk.blade_thickness * MM:7.1f} mm",
        f"  casing R_c / h_c         {casing.radius * MM:7.1f} / {casing.thickness * MM:.0f} mm",
        f"mesh: disk {f.disk_mesh_size * MM:g} mm, blade {f.blade_mesh_size * MM:g} mm, "
        f"root corners x {f.corner_refinement:g}",
        "markers: ^ hub (clamped) nodes, [] cut nodes, o tip node"])
    text_ax.text(0.0, 1.0, dims, transform=text_ax.transAxes, ha="left", va="top",
                 family="monospace", fontsize=8.8,
                 bbox=dict(boxstyle="round", fc="white", ec="0.6"))

    fig.suptitle("The 2D twin's laced disk (cases/paper-n22-k4-fem): blades on radial shanks "
                 "clamped at the hub, tied by a thin lacing ring", fontsize=12)
    fig.savefig(OUT, dpi=110)
    plt.close(fig)
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
