"""Drawing of the 2D twin's linked disk (cases/paper-n22-k4-fem, docs/fem.md).

Writes docs/fem-twin-geometry.png.

Left: the full disk and casing meshes (the mesh stage's, from the case's [fem] sizes), triangle
edges drawn thin. Middle: one sector, turned so that the middle of its platform points up,
with its P2 mesh (each triangle edge drawn through its mid-edge node): the hub (clamped), the
two shanks, the platform, its legs, the link, the blade and the tip node named. Right: zooms
on a shank's foot at the hub, the U-shaped link across a cut (sector 0 and its neighbour) and
the platform under the blade root, and the dimensions (the case's [disk] values: the drawing
follows the case file).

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
from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import geometry  # noqa: E402
from modalrub.stages import mesh as mesh_stage  # noqa: E402

CASE = ROOT / "cases" / "paper-n22-k4-fem"
OUT = ROOT / "docs" / "fem-twin-geometry.png"
MM = 1e3
ZOOM = "tab:purple"
ARROW = dict(arrowstyle="->", lw=0.8)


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


def up(r, angle):
    """(x, y) in mm of the point at radius r, ``angle`` from the vertical (turned frame;
    positive angles to the left, as in the fixed frame's counter-clockwise sense)."""
    return (-r * MM * math.sin(angle), r * MM * math.cos(angle))


def dimension(ax, p, q, text, offset=(0, 0), **kw):
    """A two-headed dimension arrow from p to q with its text at the middle (+ offset pts)."""
    ax.annotate("", p, xytext=q, arrowprops=dict(arrowstyle="<->", lw=0.8, color="k",
                                                 shrinkA=0, shrinkB=0))
    mid = (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]))
    ax.annotate(text, mid, xytext=offset, textcoords="offset points",
                fontsize=kw.pop("fontsize", 8), ha=kw.pop("ha", "center"),
                va=kw.pop("va", "center"), **kw)


def main():
    case = load_case(CASE)
    disk, casing = geometry(case)
    ds, df, cs, cf = mesh_stage.build(case)
    f = case.fem
    a = disk.sector_angle
    rh, rr, rt = disk.hub_radius, disk.root_radius, disk.tip_radius
    rp = rr - disk.platform_thickness
    ts, tl, rl = disk.shank_thickness, disk.link_thickness, disk.link_radius
    gamma = math.asin(disk.platform_width / (2 * rr))
    beta = math.asin(disk.shank_spacing / (2 * rr))
    # the platform's middle: half a sector from each cut; the sector is drawn turned so that
    # it points up (the right cut, at mid + a / 2, is then on the left)
    left = ds.points[ds.groups["left_cut"]]
    mid = float(np.arctan2(left[0, 1], left[0, 0])) + a / 2
    turn = rotation(math.pi / 2 - mid)
    P = ds.points @ turn.T * MM  # turned sector nodes, mm
    groups = {k: P[v] for k, v in ds.groups.items()}

    fig = plt.figure(figsize=(17.5, 9.4))
    outer = fig.add_gridspec(1, 3, width_ratios=[1.0, 0.42, 0.9], wspace=0.12, left=0.04,
                             right=0.99, top=0.87, bottom=0.05)
    ax0 = fig.add_subplot(outer[0])
    ax1 = fig.add_subplot(outer[1])
    right = outer[2].subgridspec(3, 2, height_ratios=[1.0, 0.8, 1.25], width_ratios=[1.0, 0.75],
                                 hspace=0.38, wspace=0.16)
    z_foot = fig.add_subplot(right[0, 0])
    z_root = fig.add_subplot(right[1, 0])
    z_link = fig.add_subplot(right[:, 1])
    text_ax = fig.add_subplot(right[2, 0])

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
                 (rh * MM * math.cos(2.4), rh * MM * math.sin(2.4)), xytext=(-380, 330),
                 fontsize=9, arrowprops=ARROW)
    # a link: in the middle of a cut (between two sectors)
    cut_angle = mid - a / 2 - 5 * a
    ax0.annotate("U-shaped links between\nneighbouring platforms",
                 (rl * MM * math.cos(cut_angle), rl * MM * math.sin(cut_angle)),
                 xytext=(-400, -330), fontsize=9, arrowprops=ARROW)
    ax0.annotate("blade tips (contact points)", tuple(df.points[df.groups["tips"][5]] * MM),
                 xytext=(150, 420), fontsize=9, arrowprops=ARROW)
    ax0.annotate("sector 0 (middle panel, turned)",
                 (0.5 * (rh + rr) * MM * math.cos(mid), 0.5 * (rh + rr) * MM * math.sin(mid)),
                 xytext=(110, -200), fontsize=9, arrowprops=ARROW)

    # --- middle: one sector, P2 mesh, turned platform-up -----------------------------------
    draw_mesh(ax1, ds, "tab:blue", 0.3, turn)
    ax1.plot(*groups["hub"].T, "^", color="k", ms=4, ls="none")
    for name in ("left_cut", "right_cut"):
        ax1.plot(*groups[name].T, "s", color="tab:green", ms=4, mfc="none", ls="none")
    ax1.plot(*groups["tips"].T, "o", color="tab:red", ms=6, ls="none")
    t = np.linspace(math.pi / 2 - a / 2, math.pi / 2 + a / 2, 50)
    for r in (rr, rh):
        ax1.plot(r * MM * np.cos(t), r * MM * np.sin(t), color="0.55", lw=0.7, ls=":")
    for s in (-1.0, 1.0):  # the sector's cut lines, hub to root circle, dotted
        ax1.plot(*np.transpose([up(rh, s * a / 2), up(rr, s * a / 2)]), color="0.55", lw=0.7,
                 ls=":")
    ax1.set_aspect("equal")
    ax1.set_xlim(-62, 80)
    ax1.set_ylim(rh * MM - 15, rt * MM + 12)
    ax1.set_xlabel("across the sector (mm)")
    ax1.set_ylabel("along the platform's middle line = radius (mm)")
    ax1.set_title(f"sector 0 ({len(ds.points)} nodes, {len(ds.cells)} P2 triangles)",
                  fontsize=10)
    ax1.annotate("hub (clamped)", up(rh, beta), xytext=(-58, rh * MM - 11), fontsize=9,
                 va="center", arrowprops=ARROW)
    shank_y = 0.5 * (rh + rl) * MM
    for s in (-1.0, 1.0):
        ax1.annotate("shanks" if s > 0 else "", (-s * disk.shank_spacing / 2 * MM * 1.0,
                                                 shank_y), xytext=(22, shank_y + 10),
                     fontsize=9, va="center", arrowprops=ARROW)
    ax1.annotate("link", up(rl, a / 2 - 0.6 * (a / 2 - gamma)), xytext=(-60, rl * MM - 22),
                 fontsize=9, va="center", arrowprops=ARROW)
    ax1.annotate("legs", up(0.5 * (rl + rp), gamma), xytext=(-60, rl * MM + 12), fontsize=9,
                 va="center", arrowprops=ARROW)
    ax1.annotate("", up(0.5 * (rl + rp), -gamma), xytext=(-44, rl * MM + 12),
                 arrowprops=ARROW)
    ax1.annotate("platform", up(rr - disk.platform_thickness / 2, -0.7 * gamma),
                 xytext=(32, rp * MM - 26), fontsize=9, va="center", arrowprops=ARROW)
    ax1.annotate("root circle", (-30, math.sqrt((rr * MM) ** 2 - 30**2)),
                 xytext=(-60, rr * MM + 25), fontsize=9, arrowprops=ARROW)
    ax1.annotate("cut", up(rl, -a / 2), xytext=(50, rl * MM - 22), fontsize=9, va="center",
                 color="tab:green", arrowprops=dict(ARROW, color="tab:green"))
    ax1.annotate("blade", (25, 380), xytext=(45, 345), fontsize=9, arrowprops=ARROW)
    tip = groups["tips"][0]
    ax1.annotate("tip node\n(R_b, 0)", tuple(tip), xytext=(tip[0] - 55, tip[1] - 4),
                 fontsize=9, va="center", arrowprops=ARROW)

    # --- right: zooms ----------------------------------------------------------------------
    def zoom(ax, number, centre, half_w, half_h, title, lw=0.6, frame=None):
        """Zoom ``number`` on ax; ``frame`` (a turn of the fixed frame) defaults to the
        middle panel's; the zoomed box is drawn on the middle panel."""
        frame = turn if frame is None else frame
        Q = ds.points @ frame.T * MM
        draw_mesh(ax, ds, "tab:blue", lw, frame)
        ax.plot(*Q[ds.groups["hub"]].T, "^", color="k", ms=5, ls="none")
        for name in ("left_cut", "right_cut"):
            ax.plot(*Q[ds.groups[name]].T, "s", color="tab:green", ms=5, mfc="none",
                    ls="none")
        x0, x1 = centre[0] - half_w, centre[0] + half_w
        y0, y1 = centre[1] - half_h, centre[1] + half_h
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7.5)
        ax.set_title(title, fontsize=9)
        box = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]) @ (
            turn @ frame.T).T
        ax1.plot(*box.T, color=ZOOM, lw=0.9)
        corner = box[np.argmax(box[:, 0] + box[:, 1])]
        ax1.text(corner[0] + 1, corner[1], str(number), color=ZOOM, fontsize=9,
                 fontweight="bold", va="top", ha="left")
        for side in ("bottom", "top", "left", "right"):
            ax.spines[side].set_color(ZOOM)
            ax.spines[side].set_linewidth(1.2)

    # 1: the foot of a shank on the hub circle (the + side shank: on the right, turned)
    foot = up(rh, -beta)
    zoom(z_foot, 1, (0.0, foot[1] + 5), 12.0, 8.0,
         "1: the shanks' feet on the hub circle (clamped)")
    for x in np.linspace(-11, 11, 23):  # clamp hatching below the hub circle
        z_foot.plot([x, x - 1.2], [rh * MM - 0.4, rh * MM - 2.2], color="0.3", lw=0.6)
    for s in (-1.0, 1.0):
        x = -s * disk.shank_spacing / 2 * MM
        z_foot.plot([x, x], [foot[1] - 2, foot[1] + 14], color="0.4", lw=0.6, ls="-.")
    dimension(z_foot, (foot[0] - ts / 2 * MM, foot[1] + 10), (foot[0] + ts / 2 * MM,
                                                               foot[1] + 10),
              f"t_s = {ts * MM:.2f}", offset=(0, 8))
    dimension(z_foot, (-disk.shank_spacing / 2 * MM, foot[1] + 3),
              (disk.shank_spacing / 2 * MM, foot[1] + 3),
              f"spacing {disk.shank_spacing * MM:.1f}\n(centre lines, at R_r)", offset=(0, 0),
              fontsize=7.5, bbox=dict(fc="white", ec="none", pad=0.5))
    z_foot.text(0.0, rh * MM - 2.6, "hub (clamped)", ha="center", va="center", fontsize=8,
                bbox=dict(fc="white", ec="none", pad=0.5))

    # 2: the U-shaped link across the left cut, drawn with the cut upright: sector 0 (blue) on
    # the left, its neighbour (grey) on the right
    phi_l = mid - a / 2
    frame = rotation(math.pi / 2 - phi_l)
    draw_mesh(z_link, ds, "0.6", 0.5, frame @ rotation(-a))
    y0, y1 = (rl - tl / 2) * MM - 6.0, rr * MM + 2.0
    c2 = (0.0, 0.5 * (y0 + y1))
    zoom(z_link, 2, c2, 17.0, 0.5 * (y1 - y0),
         "2: a U-shaped link across a cut\n(cut upright): sector 0 (blue),\n"
         "its neighbour (grey); the cut\nnodes [] tie the two", lw=0.5, frame=frame)
    ang = a / 2 - gamma  # the legs' outer lines, either side of the cut (turned frame)
    z_link.annotate("leg", up(0.5 * (rl + rp), ang), xytext=(-8, c2[1] + 4), fontsize=8,
                    ha="center", arrowprops=ARROW)
    z_link.annotate("neighbour's\nleg", up(0.5 * (rl + rp), -ang), xytext=(6, c2[1] + 8),
                    fontsize=8, ha="center", arrowprops=ARROW)
    z_link.annotate("link (arc)", up(rl, 0.5 * ang), xytext=(0, rl * MM + 8), fontsize=8,
                    ha="center", arrowprops=ARROW)
    z_link.annotate("", up(rl, -0.5 * ang), xytext=(0, rl * MM + 7.5), arrowprops=ARROW)
    z_link.annotate("platform", up(rr - 0.3 * disk.platform_thickness, ang + 0.004),
                    xytext=(-4, rp * MM - 6), fontsize=8, ha="center", arrowprops=ARROW)
    z_link.annotate("cut", up(rl, 0.0), xytext=(0, rl * MM - 4.5), fontsize=8,
                    color="tab:green", ha="center", va="center",
                    arrowprops=dict(ARROW, color="tab:green"))
    x_t = up(rl, -0.75 * ang)[0]
    dimension(z_link, (x_t, (rl - tl / 2) * MM), (x_t, (rl + tl / 2) * MM), "")
    z_link.annotate(f"t_l = {tl * MM:.2f}", (x_t, (rl - tl / 2) * MM), xytext=(0, -8),
                    textcoords="offset points", fontsize=8, va="top", ha="center")
    z_link.set_xlabel("mm (across the cut)", fontsize=8)
    z_link.set_anchor("N")

    # 3: the platform under the blade root, the shanks' tops, the legs' tops
    c3 = (0.0, rr * MM - 4)
    zoom(z_root, 3, c3, 37.0, 13.0, "3: the platform under the blade root (graded corners)",
         lw=0.45)
    pw = disk.platform_width * MM
    dimension(z_root, (-pw / 2, rr * MM + 5), (pw / 2, rr * MM + 5),
              f"platform width {pw:.0f} (chord)", offset=(-52, 6), ha="left")
    x_end = up(rr, -gamma)[0] + 2.5
    dimension(z_root, (x_end, rp * MM), (x_end, rr * MM),
              f"t_p = {disk.platform_thickness * MM:.0f}", offset=(4, 0), ha="left")

    text_ax.axis("off")
    dims = "\n".join([
        "dimensions (mm; the case's [disk], [casing])",
        f"  hub radius (clamped)            {rh * MM:7.2f}",
        f"  shank_thickness      t_s        {ts * MM:7.2f}",
        f"  shank_spacing (at the root)     {disk.shank_spacing * MM:7.2f}",
        f"  platform_thickness   t_p        {disk.platform_thickness * MM:7.2f}",
        f"  platform_width (chord at R_r)   {disk.platform_width * MM:7.2f}",
        f"  link_thickness       t_l        {tl * MM:7.2f}",
        f"  link_radius (mean)   r_l        {rl * MM:7.2f}",
        f"  root radius R_r = R_b - L       {rr * MM:7.2f}",
        f"  tip radius R_b                  {rt * MM:7.2f}",
        f"  blade thickness h_b             {disk.blade_thickness * MM:7.2f}",
        f"  casing R_c / h_c                {casing.radius * MM:7.2f} / "
        f"{casing.thickness * MM:.0f}"])
    dims += "\n".join([
        "",
        f"mesh: disk {f.disk_mesh_size * MM:g} mm, blade {f.blade_mesh_size * MM:g} mm "
        f"(shanks, links:",
        f"  as many elements across); corners x {f.corner_refinement:g}",
        "markers: ^ hub (clamped), [] cut, o tip node"])
    text_ax.text(0.0, 1.0, dims, transform=text_ax.transAxes, ha="left", va="top",
                 family="monospace", fontsize=8.4,
                 bbox=dict(boxstyle="round", fc="white", ec="0.6"))

    fig.suptitle("The 2D twin's linked disk (cases/paper-n22-k4-fem): each blade on a "
                 "platform carried by two radial shanks clamped at the hub,\nneighbouring "
                 "platforms joined by thin U-shaped links", fontsize=12)
    fig.savefig(OUT, dpi=110)
    plt.close(fig)
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
