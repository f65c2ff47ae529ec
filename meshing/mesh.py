"""gmsh meshes of the bladed disk and the casing: one periodic sector each, and the full 360 deg.

The sector is meshed by gmsh with a periodic constraint between its two cuts (the right cut's
mesh is the left cut's turned by the sector angle a), so that the cyclic reduction can tie
them node to node. The full mesh is the sector mesh turned N times with the cut nodes merged:
sector and full annulus are then the same mesh, and the cyclic solve must reproduce the full
solve to solver precision.

Sectors (angles counter-clockwise, docs/model.md 3.1):
- disk: the annular sector hub_radius <= r <= root_radius between two radial cuts, carrying
  blade 0 whose tip is at (R_b, 0); the cuts lie half a sector either side of the blade root.
  The blade is the reference line of :func:`meshing.geometry.blade_line` thickened by h_b/2
  on both sides, closed at the tip by a straight edge whose mid-point (the blade-tip point
  of the contact model) is a mesh node;
- casing: the annular sector R_c - h_c/2 <= r <= R_c + h_c/2, -a/2 <= theta <= a/2, with
  uniformly spaced nodes on its inner face (the contact surface).

Node groups (:class:`MeshData.groups`, indices into ``points``): "hub" (the clamped inner
edge of the disk), "tips" (one node per blade, ordered by blade), "contact" (the casing's inner
face), "left_cut" / "right_cut" (sector only; entry i of one is the partner of entry i of the
other). The .msh files carry the same sets as physical groups.
"""

from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import gmsh
import numpy as np
from scipy.spatial import cKDTree

from meshing.geometry import BladedDisk, Casing, blade_line

__all__ = ["GeometryError", "MeshData", "disk_sector_mesh", "casing_sector_mesh", "full_mesh",
           "write_msh", "read_msh", "rotation"]


class GeometryError(ValueError):
    """A geometry the mesher cannot draw; ``key`` names the [disk] value to change."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key


# gmsh element types: 3- and 6-node triangles, point
_TRI = {1: 2, 2: 9}
_POINT = 15


def rotation(angle: float) -> np.ndarray:
    """(2, 2) counter-clockwise rotation matrix."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class MeshData:
    """A triangle mesh with its node groups.

    Parameters
    ----------
    points : (n, 2) node coordinates (m).
    cells : (c, 3) or (c, 6) node indices per triangle, gmsh order (corners, then mid-edges).
    groups : name -> (m,) int node indices (module docstring).
    n_sectors : N, the number of sectors of the whole structure.
    sector : True for one sector, False for the full 360 deg mesh.
    """

    points: np.ndarray
    cells: np.ndarray
    groups: dict = field(default_factory=dict)
    n_sectors: int = 1
    sector: bool = False

    def __post_init__(self):
        if self.points.ndim != 2 or self.points.shape[1] != 2:
            raise ValueError(f"points must be (n, 2), got {self.points.shape}")
        if self.cells.ndim != 2 or self.cells.shape[1] not in (3, 6):
            raise ValueError(f"cells must be (c, 3) or (c, 6), got {self.cells.shape}")
        if self.cells.size and (self.cells.min() < 0 or self.cells.max() >= len(self.points)):
            raise ValueError("cells refer to missing points")
        if self.sector and len(self.groups.get("left_cut", ())) != len(
                self.groups.get("right_cut", ())):
            raise ValueError("a sector needs left_cut and right_cut of equal length")

    @property
    def order(self) -> int:
        return 1 if self.cells.shape[1] == 3 else 2

    @property
    def sector_angle(self) -> float:
        return 2 * math.pi / self.n_sectors


_depth = [0]  # nesting depth of _gmsh_model (gmsh 4.8 cannot tell whether it is initialised)


@contextlib.contextmanager
def _gmsh_model(name: str):
    """A fresh gmsh model; gmsh is initialised (quietly) for the outermost use and finalised."""
    if _depth[0] == 0:
        gmsh.initialize(readConfigFiles=False)
        gmsh.option.setNumber("General.Terminal", 0)
    _depth[0] += 1
    gmsh.model.add(name)
    try:
        yield gmsh.model
    finally:
        gmsh.model.remove()
        _depth[0] -= 1
        if _depth[0] == 0:
            gmsh.finalize()


def _blade_edge(disk: BladedDisk, xi: np.ndarray, side: float) -> np.ndarray:
    """(n, 2) points of a blade's side edge: the reference line offset by side * h_b / 2."""
    eps = 1e-6
    p = blade_line(disk, xi)
    t = (blade_line(disk, xi + eps) - blade_line(disk, xi - eps)) / (2 * eps)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    normal = np.stack([-t[:, 1], t[:, 0]], axis=1)  # tangent turned +90 deg
    return p + side * 0.5 * disk.blade_thickness * normal


def _root_xi(disk: BladedDisk, side: float) -> float:
    """Where a side edge crosses the root circle r = R_r (bisection on xi)."""
    lo, hi = -0.5, 0.5
    f = lambda x: np.hypot(*_blade_edge(disk, np.array([x]), side)[0]) - disk.root_radius  # noqa: E731
    if f(lo) > 0 or f(hi) < 0:
        raise GeometryError("blade_length", "a blade edge does not cross the root circle "
                            f"(blade_length {disk.blade_length:g} m)")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def _extract(model, n_sectors: int, sector: bool, names: dict) -> MeshData:
    """Nodes, triangles and node groups of the current gmsh model."""
    tags, coords, _ = model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1)
    index[tags.astype(int)] = np.arange(len(tags))
    points = coords.reshape(-1, 3)[:, :2].copy()
    cells = []
    for etype in _TRI.values():
        _, enodes = model.mesh.getElementsByType(etype)
        if len(enodes):
            nv = 3 if etype == 2 else 6
            cells.append(index[enodes.astype(int)].reshape(-1, nv))
    if len(cells) != 1:
        raise RuntimeError("expected one kind of triangle in the mesh")
    cells = cells[0]
    # drop nodes no triangle uses (the arcs' centre point)
    used = np.zeros(len(points), bool)
    used[cells.ravel()] = True
    renumber = np.cumsum(used) - 1
    index = np.where(index >= 0, renumber[np.maximum(index, 0)], -1)
    cells, points = renumber[cells], points[used]
    groups = {}
    for name, (dim, ptag) in names.items():
        ntags, _ = model.mesh.getNodesForPhysicalGroup(dim, ptag)
        groups[name] = index[ntags.astype(int)]
    return MeshData(points=points, cells=cells, groups=groups, n_sectors=n_sectors,
                    sector=sector)


def _pair_cuts(points, left, right, angle) -> tuple[np.ndarray, np.ndarray]:
    """Order right-cut nodes so that right[i] = rotation(angle) @ left[i] (to 1e-9 relative)."""
    turned = points[left] @ rotation(angle).T
    dist, idx = cKDTree(points[right]).query(turned)
    scale = np.abs(points).max()
    if len(left) != len(right) or dist.max() > 1e-9 * scale or len(set(idx)) != len(idx):
        raise RuntimeError("the sector's cut meshes do not match (periodic meshing failed)")
    return left, right[idx]


def _finish_sector(model, n_sectors, names) -> MeshData:
    mesh = _extract(model, n_sectors, True, names)
    g = dict(mesh.groups)
    g["left_cut"], g["right_cut"] = _pair_cuts(mesh.points, g["left_cut"], g["right_cut"],
                                               mesh.sector_angle)
    return MeshData(points=mesh.points, cells=mesh.cells, groups=g, n_sectors=n_sectors,
                    sector=True)


def disk_sector_mesh(disk: BladedDisk, *, mesh_size: float, blade_mesh_size: float,
                     order: int = 2, blade_points: int = 24,
                     corner_refinement: float = 1.0) -> MeshData:
    """One periodic sector of the bladed disk (module docstring), meshed by gmsh.

    Parameters
    ----------
    disk : the geometry.
    mesh_size, blade_mesh_size : target element sizes in the disk annulus and the blade (m).
    order : 1 or 2, the triangles' geometric order (and the Lagrange degree used on them).
    blade_points : interpolation points of each blade side spline.
    corner_refinement : element size at the blade-root corners, as a fraction of
        blade_mesh_size (the size grows linearly away from them).
    """
    a = disk.sector_angle
    xi_root = {s: _root_xi(disk, s) for s in (1.0, -1.0)}
    root_pts = {s: _blade_edge(disk, np.array([xi_root[s]]), s)[0] for s in (1.0, -1.0)}
    ang = {s: math.atan2(root_pts[s][1], root_pts[s][0]) for s in (1.0, -1.0)}
    mid = 0.5 * (ang[1.0] + ang[-1.0])
    phi_l, phi_r = mid - a / 2, mid + a / 2
    if not phi_l < ang[-1.0] < ang[1.0] < phi_r:
        raise GeometryError("blade_thickness", "the blade root is wider than a sector "
                            f"(blade_thickness {disk.blade_thickness:g} m too large)")
    if disk.linked:
        _check_linked(disk, mid, ang, phi_r)
    with _gmsh_model("disk_sector") as model:
        geo = model.geo
        pt = lambda x, y, lc: geo.addPoint(x, y, 0.0, lc)  # noqa: E731
        polar = lambda r, t, lc: pt(r * math.cos(t), r * math.sin(t), lc)  # noqa: E731
        o = pt(0, 0, mesh_size)
        sides = {}
        for s in (1.0, -1.0):
            xi = np.linspace(xi_root[s], 1.0, blade_points)
            e = _blade_edge(disk, xi, s)
            e[0] = root_pts[s]
            sides[s] = [pt(x, y, blade_mesh_size) for x, y in e]
            # graded mesh at the re-entrant root corners (elasticity singularity r^0.54)
            geo.mesh.setSize([(0, sides[s][0])], blade_mesh_size * corner_refinement)
        if disk.linked:
            loop, hub, cut_l, cut_r = _linked_outline(disk, geo, polar, o, sides, mid, phi_l,
                                                      phi_r, blade_mesh_size,
                                                      corner_refinement)
        else:
            loop, hub, cut_l, cut_r = _solid_outline(disk, geo, polar, o, sides, phi_l, phi_r,
                                                     mesh_size, blade_mesh_size)
        tip_mid = sides["tip"]
        surf = geo.addPlaneSurface([geo.addCurveLoop(c) for c in loop])
        geo.remove([(0, o)])
        geo.synchronize()
        # right cut = left cut turned by a (the left cut runs outward -> inward, the right
        # inward -> outward)
        c, s_ = math.cos(a), math.sin(a)
        affine = [c, -s_, 0, 0, s_, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        model.mesh.setPeriodic(1, [cut_r], [cut_l], affine)
        names = {}
        for i, (name, dim, ents) in enumerate([
                ("domain", 2, [surf]), ("hub", 1, hub), ("left_cut", 1, [cut_l]),
                ("right_cut", 1, [cut_r]), ("tips", 0, [tip_mid])]):
            tag = model.addPhysicalGroup(dim, ents, i + 1)
            model.setPhysicalName(dim, tag, name)
            names[name] = (dim, tag)
        del names["domain"]
        _generate(model, order)
        return _finish_sector(model, disk.n_blades, names)


def _check_linked(disk: BladedDisk, mid: float, ang: dict, phi_r: float) -> None:
    """The linked disk's parts fit in the sector without touching (GeometryError if not)."""
    rr, rh = disk.root_radius, disk.hub_radius
    rp = rr - disk.platform_thickness
    lo = disk.link_radius - disk.link_thickness / 2
    gamma = math.asin(disk.platform_width / (2 * rr))
    beta = math.asin(disk.shank_spacing / (2 * rr))
    half = disk.shank_thickness / 2
    if not mid - gamma < ang[-1.0] < ang[1.0] < mid + gamma:
        raise GeometryError("platform_width", "the platform is narrower than the blade root "
                            f"(platform_width {disk.platform_width:g} m too small)")
    if not mid + gamma < phi_r - math.asin(disk.link_thickness / rp):
        raise GeometryError("platform_width", "the platform and its legs are wider than a "
                            f"sector (platform_width {disk.platform_width:g} m too large)")
    if not beta > math.asin(half / rh):
        raise GeometryError("shank_spacing", "the two shanks overlap at the hub "
                            f"(shank_spacing {disk.shank_spacing:g} m too small)")
    # the gap between a shank's outer side and the leg's inner side grows with r: it is
    # smallest at the leg's foot, r = link_radius - link_thickness / 2; one link thickness
    if not beta + math.asin(half / lo) < gamma - 2 * math.asin(disk.link_thickness / lo):
        raise GeometryError("shank_spacing", "the shanks do not fit between the legs down to "
                            f"the links (shank_spacing {disk.shank_spacing:g} m too large, or "
                            "platform_width too small)")


def _blade_curves(disk, geo, sides, blade_mesh_size) -> list:
    """The blade's outline from its + root corner round the tip to its - root corner."""
    tip = blade_line(disk, np.array([1.0]))[0]
    sides["tip"] = tip_mid = geo.addPoint(tip[0], tip[1], 0.0, blade_mesh_size)
    return [geo.addSpline(sides[1.0]), geo.addLine(sides[1.0][-1], tip_mid),
            geo.addLine(tip_mid, sides[-1.0][-1]), geo.addSpline(sides[-1.0][::-1])]


def _solid_outline(disk, geo, polar, o, sides, phi_l, phi_r, mesh_size, blade_mesh_size):
    """Curve loop of the solid annulus sector with its blade; (loop, hub, cut_l, cut_r)."""
    rr, rh = disk.root_radius, disk.hub_radius
    hub_l, hub_r = polar(rh, phi_l, mesh_size), polar(rh, phi_r, mesh_size)
    root_l, root_r = polar(rr, phi_l, mesh_size), polar(rr, phi_r, mesh_size)
    hub = geo.addCircleArc(hub_l, o, hub_r)
    cut_r = geo.addLine(hub_r, root_r)
    cut_l = geo.addLine(root_l, hub_l)
    loop = ([hub, cut_r, geo.addCircleArc(root_r, o, sides[1.0][0])]
            + _blade_curves(disk, geo, sides, blade_mesh_size)
            + [geo.addCircleArc(sides[-1.0][0], o, root_l), cut_l])
    return [loop], [hub], cut_l, cut_r


def _linked_outline(disk, geo, polar, o, sides, mid, phi_l, phi_r, blade_mesh_size,
                    corner_refinement):
    """Curve loop of the linked sector: two shanks, the platform, the links, the blade;
    (loops, hub curves, cut_l, cut_r).

    Angles about ``mid`` (the middle of the blade root): the platform is the annular sector
    R_r - t_p <= r <= R_r, |theta - mid| <= gamma (gamma from the platform width, a chord at
    R_r); the shanks are strips of half-width t_s / 2 about the radial lines at mid +- beta
    (beta from the shank spacing), from the hub circle to the platform; at each end of the
    platform a leg (a strip of thickness t_l inside the radial end line) hangs down to the
    link, an arc strip r_l +- t_l / 2 running to the cut, where it meets the neighbour's.
    """
    rr, rh = disk.root_radius, disk.hub_radius
    rp = rr - disk.platform_thickness
    lo, hi = disk.link_radius - disk.link_thickness / 2, disk.link_radius + disk.link_thickness / 2
    gamma = math.asin(disk.platform_width / (2 * rr))
    beta = math.asin(disk.shank_spacing / (2 * rr))
    half = disk.shank_thickness / 2
    # sizes relative to the blade's (so that blade_mesh_size refines everything): shanks and
    # links at least as many elements across as the blade, graded like the blade at the
    # re-entrant corners
    scale = blade_mesh_size / disk.blade_thickness
    shank = scale * min(disk.blade_thickness, disk.shank_thickness)
    link = scale * min(disk.blade_thickness, disk.link_thickness)
    plate = scale * disk.blade_thickness
    arc, line = geo.addCircleArc, geo.addLine

    def shank_side(c, r, s, size):  # side s (+1: larger angles) of the shank about angle c
        return polar(r, c + s * math.asin(half / r), size)

    def leg_inner(s, r, size):  # inner side of the leg at the platform's end s
        return polar(r, mid + s * (gamma - math.asin(disk.link_thickness / r)), size)

    cut = {(s, r): polar(r, phi_r if s > 0 else phi_l, link) for s in (1.0, -1.0)
           for r in (lo, hi)}
    cut_r = line(cut[1.0, lo], cut[1.0, hi])
    cut_l = line(cut[-1.0, hi], cut[-1.0, lo])
    loop, hubs = [], []
    # underneath, left to right: link, leg, platform underside, the two shanks' feet
    leg_lo = {s: leg_inner(s, lo, link * corner_refinement) for s in (1.0, -1.0)}
    leg_top = {s: leg_inner(s, rp, link * corner_refinement) for s in (1.0, -1.0)}
    loop += [arc(cut[-1.0, lo], o, leg_lo[-1.0]), line(leg_lo[-1.0], leg_top[-1.0])]
    previous = leg_top[-1.0]
    for c in (mid - beta, mid + beta):
        top = {s: shank_side(c, rp, s, shank * corner_refinement) for s in (1.0, -1.0)}
        foot = {s: shank_side(c, rh, s, shank) for s in (1.0, -1.0)}
        hubs.append(arc(foot[-1.0], o, foot[1.0]))
        loop += [arc(previous, o, top[-1.0]), line(top[-1.0], foot[-1.0]), hubs[-1],
                 line(foot[1.0], top[1.0])]
        previous = top[1.0]
    loop += [arc(previous, o, leg_top[1.0]), line(leg_top[1.0], leg_lo[1.0]),
             arc(leg_lo[1.0], o, cut[1.0, lo]), cut_r]
    # above, right to left: link top, the platform's end, root circle, blade, and back
    end = {(s, r): polar(r, mid + s * gamma, size) for s in (1.0, -1.0)
           for r, size in ((hi, link * corner_refinement), (rr, plate))}
    loop += [arc(cut[1.0, hi], o, end[1.0, hi]), line(end[1.0, hi], end[1.0, rr]),
             arc(end[1.0, rr], o, sides[1.0][0])]
    loop += _blade_curves(disk, geo, sides, blade_mesh_size)
    loop += [arc(sides[-1.0][0], o, end[-1.0, rr]), line(end[-1.0, rr], end[-1.0, hi]),
             arc(end[-1.0, hi], o, cut[-1.0, hi]), cut_l]
    return [loop], hubs, cut_l, cut_r


def casing_sector_mesh(casing: Casing, *, n_sectors: int, mesh_size: float,
                       order: int = 2) -> MeshData:
    """One periodic sector of the casing ring, -a/2 <= theta <= a/2, a = 2 pi / n_sectors.

    The mesh is structured (transfinite): the inner face carries ceil(arc / mesh_size)
    elements of equal length, the thickness ceil(h_c / mesh_size) (at least 2).
    """
    a = 2 * math.pi / n_sectors
    ri, ro = casing.inner_radius, casing.outer_radius
    n_arc = max(2, math.ceil(ri * a / mesh_size))
    n_thk = max(2, math.ceil(casing.thickness / mesh_size))
    with _gmsh_model("casing_sector") as model:
        geo = model.geo
        o = geo.addPoint(0, 0, 0, mesh_size)
        p = [geo.addPoint(r * math.cos(t), r * math.sin(t), 0, mesh_size)
             for r, t in ((ri, -a / 2), (ri, a / 2), (ro, a / 2), (ro, -a / 2))]
        inner = geo.addCircleArc(p[0], o, p[1])
        cut_r = geo.addLine(p[1], p[2])
        outer = geo.addCircleArc(p[2], o, p[3])
        cut_l = geo.addLine(p[3], p[0])
        surf = geo.addPlaneSurface([geo.addCurveLoop([inner, cut_r, outer, cut_l])])
        geo.remove([(0, o)])
        for curve, n in ((inner, n_arc), (outer, n_arc), (cut_r, n_thk), (cut_l, n_thk)):
            geo.mesh.setTransfiniteCurve(curve, n + 1)
        geo.mesh.setTransfiniteSurface(surf, "Alternate")
        geo.synchronize()
        c, s = math.cos(a), math.sin(a)
        model.mesh.setPeriodic(1, [cut_r], [cut_l], [c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0,
                                                     0, 0, 0, 1])
        names = {}
        for i, (name, dim, ents) in enumerate([
                ("domain", 2, [surf]), ("contact", 1, [inner]), ("left_cut", 1, [cut_l]),
                ("right_cut", 1, [cut_r])]):
            tag = model.addPhysicalGroup(dim, ents, i + 1)
            model.setPhysicalName(dim, tag, name)
            names[name] = (dim, tag)
        del names["domain"]
        _generate(model, order)
        return _finish_sector(model, n_sectors, names)


def _generate(model, order: int) -> None:
    if order not in (1, 2):
        raise ValueError(f"element order must be 1 or 2, got {order}")
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    model.mesh.generate(2)
    model.mesh.setOrder(order)


def full_mesh(sector: MeshData) -> MeshData:
    """The full 360 deg mesh: the sector turned N times, cut nodes merged.

    Node numbering: sector n (n = 0 .. N-1) owns the nodes ``n * m + j`` where j runs over
    the sector's nodes that are not on its right cut (m of them), in the sector's order; the
    right cut of sector n is the left cut of sector n + 1. Groups: "hub", "tips", "contact"
    as present in the sector; tips ordered by blade (sector) number.
    """
    if not sector.sector:
        raise ValueError("full_mesh needs a sector mesh")
    n, a = sector.n_sectors, sector.sector_angle
    left, right = sector.groups["left_cut"], sector.groups["right_cut"]
    npts = len(sector.points)
    keep = np.ones(npts, bool)
    keep[right] = False
    m = int(keep.sum())
    local = np.full(npts, -1)
    local[keep] = np.arange(m)
    points = np.concatenate([sector.points[keep] @ rotation(i * a).T for i in range(n)])

    def full_index(nodes, i):
        nodes = np.asarray(nodes)
        out = i * m + local[nodes]
        on_right = ~keep[nodes]
        if on_right.any():
            partner = np.empty(npts, int)
            partner[right] = left
            out[on_right] = ((i + 1) % n) * m + local[partner[nodes[on_right]]]
        return out

    cells = np.concatenate([full_index(sector.cells, i) for i in range(n)])
    groups = {}
    for name in ("hub", "tips", "contact"):
        if name in sector.groups:
            groups[name] = np.unique(np.concatenate(
                [full_index(sector.groups[name], i) for i in range(n)]))
    if "tips" in groups:  # one per sector, in sector order
        groups["tips"] = np.concatenate([full_index(sector.groups["tips"], i)
                                         for i in range(n)])
    return MeshData(points=points, cells=cells, groups=groups, n_sectors=n, sector=False)


def write_msh(path: str | Path, mesh: MeshData) -> None:
    """Write a mesh and its node groups as a gmsh .msh file (format 4.1).

    Each node group is a physical group of discrete points (dim 0, one entity per node), so a
    reader needs no boundary elements. The sector flag and N are physical-group names too.
    The caller writes to a temporary name and renames it (``rom.atomic_path``).
    """
    path = Path(path)
    with _gmsh_model("mesh") as model:
        surf = model.addDiscreteEntity(2)
        tags = np.arange(1, len(mesh.points) + 1)
        xyz = np.zeros((len(mesh.points), 3))
        xyz[:, :2] = mesh.points
        model.mesh.addNodes(2, surf, tags, xyz.ravel())
        model.mesh.addElementsByType(surf, _TRI[mesh.order],
                                     np.arange(1, len(mesh.cells) + 1),
                                     (mesh.cells + 1).ravel())
        etag = len(mesh.cells) + 1
        ptag = 1
        tag = model.addPhysicalGroup(2, [surf], ptag)
        model.setPhysicalName(2, tag, f"domain n_sectors={mesh.n_sectors} "
                                      f"sector={int(mesh.sector)}")
        for name, nodes in mesh.groups.items():
            ents = []
            for node in np.asarray(nodes):
                e = model.addDiscreteEntity(0)
                model.mesh.addElementsByType(e, _POINT, [etag], [int(node) + 1])
                etag += 1
                ents.append(e)
            ptag += 1
            model.addPhysicalGroup(0, ents, ptag)
            model.setPhysicalName(0, ptag, name)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.SaveAll", 0)
        if path.suffix == ".msh":
            gmsh.write(str(path))
        else:  # gmsh picks the format from the extension
            gmsh.write(str(path) + ".msh")
            os.replace(str(path) + ".msh", path)


def read_msh(path: str | Path) -> MeshData:
    """Read a mesh written by :func:`write_msh`; a wrong file raises ValueError."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such mesh file")
    with _gmsh_model("read"):
        try:
            gmsh.merge(str(path))
        except Exception as err:
            raise ValueError(f"{path}: not a readable .msh file ({err})") from None
        model = gmsh.model
        info, names = None, {}
        for dim, tag in model.getPhysicalGroups():
            name = model.getPhysicalName(dim, tag)
            if dim == 2 and name.startswith("domain"):
                info = dict(kv.split("=") for kv in name.split()[1:])
            elif dim == 0:
                names[name] = (dim, tag)
        if info is None:
            raise ValueError(f"{path}: no 'domain' physical group (not written by modalrub)")
        tags, coords, _ = model.mesh.getNodes()
        index = np.full(int(tags.max()) + 1, -1)
        index[tags.astype(int)] = np.arange(len(tags))
        points = coords.reshape(-1, 3)[:, :2].copy()
        cells = None
        for order, etype in _TRI.items():
            _, enodes = model.mesh.getElementsByType(etype)
            if len(enodes):
                cells = index[enodes.astype(int)].reshape(-1, 3 * order)
        if cells is None:
            raise ValueError(f"{path}: no triangles")
        groups = {}
        for name, (dim, ptag) in names.items():
            # entity order = group order (write_msh adds one point entity per node, in order)
            nodes = []
            for ent in model.getEntitiesForPhysicalGroup(dim, ptag):
                _, enodes = model.mesh.getElementsByType(_POINT, int(ent))
                nodes.append(enodes)
            groups[name] = index[np.concatenate(nodes).astype(int)]
    return MeshData(points=points, cells=cells, groups=groups,
                    n_sectors=int(info["n_sectors"]), sector=bool(int(info["sector"])))
