"""The ``modes`` stage for the 2D continuum model (``model = "fem"``).

Reads the meshes of the ``mesh`` stage, computes the lowest pair of each nodal diameter with
dolfinx + SLEPc (``fem``: one cyclic sector per k, or the full annulus when
``fem.sector = false``) and returns them as ``rom.StructureModes`` on the full 360 deg mesh:
- disk: clamped at the hub; interface = the N blade-tip points (the mid-points of the tip
  edges, blade j at theta_j = 2 pi j / N), radial / tangential in the polar frame there;
- casing: free (its three rigid-body modes never enter: the cyclic problems with k >= 2 have
  none); interface = ``fem.casing_interface_points`` equally spaced points of the inner face
  (the contact surface, radius R_c - h_c / 2, starting at theta = 0), where the FE field is
  interpolated by the face edges' shape functions; "fourier" interpolation between them.
Mass and stiffness are the full-mesh matrices, clamped dofs decoupled (unit mass, zero
stiffness), so that physical-coordinate corrections and full-order runs can use them. The
stress and rotation rows are those of ``fem.stress`` at the boundary vertices of the full mesh
(their angles in each structure's own frame: the disk's rotating, the casing's fixed).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from fem import Material, cyclic_modes, full_annulus_modes
from fem.bases import craig_bampton, diameter_frequencies, diameter_modes
from fem.stress import boundary_vertices, recovery
from meshing.mesh import full_mesh, read_msh
from modalrub.errors import CaseError
from modalrub.schema import Case
from modalrub.stages import mesh as mesh_stage
from rom import ModeSet, StructureModes
from rom.files import DamagedFileError

__all__ = ["compute", "face_interpolation", "interface_operators"]


def interface_operators(nodes, angles: np.ndarray, ndof: int
                        ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """(n, ndof) radial and tangential displacement at points seen at polar angles ``angles``.

    nodes : (n,) node indices (the field at the nodes), or an (n, nnodes) sparse matrix of
        interpolation weights (the field between nodes).
    u_r = cos(t) u_x + sin(t) u_y, u_t = -sin(t) u_x + cos(t) u_y (dof 2 i + c).
    """
    n = len(angles)
    if not sp.issparse(nodes):
        nodes = np.asarray(nodes)
        nodes = sp.csr_matrix((np.ones(n), (np.arange(n), nodes)), shape=(n, ndof // 2))
    W = sp.csr_matrix(nodes)
    c, s = sp.diags(np.cos(angles)), sp.diags(np.sin(angles))
    ex = sp.kron(W, sp.csr_matrix([[1.0, 0.0]]), format="csr")  # u_x at the points
    ey = sp.kron(W, sp.csr_matrix([[0.0, 1.0]]), format="csr")
    return (c @ ex + s @ ey).tocsr(), (-s @ ex + c @ ey).tocsr()


def face_interpolation(points: np.ndarray, cells: np.ndarray, face: np.ndarray,
                       angles: np.ndarray) -> sp.csr_matrix:
    """(n, nnodes) weights of the FE field on a circular face at polar angles ``angles``.

    The face's element edges must be equally spaced in angle (the casing's transfinite inner
    face); on the edge from vertex angle t0 to t1, xi = (t - t0) / (t1 - t0) and the weights
    are the edge's Lagrange shape functions (P1: 1 - xi, xi; P2: (1 - xi)(1 - 2 xi),
    xi (2 xi - 1) and 4 xi (1 - xi) for the mid-edge node).
    """
    face = np.asarray(face)
    corners = np.unique(cells[:, :3])
    verts = np.intersect1d(face, corners)
    mids = np.setdiff1d(face, corners)
    ang = lambda i: np.mod(np.arctan2(points[i, 1], points[i, 0]), 2 * np.pi)  # noqa: E731
    tv = ang(verts)
    order = np.argsort(tv)
    verts, tv = verts[order], tv[order]
    ne = len(verts)
    step = 2 * np.pi / ne
    if np.abs(np.diff(tv) - step).max() > 1e-9 or len(mids) not in (0, ne):
        raise ValueError("the contact face's edges are not equally spaced in angle")
    rel = np.mod(angles - tv[0], 2 * np.pi) / step
    edge = np.minimum(np.floor(rel).astype(int), ne - 1)
    xi = rel - edge
    v0, v1 = verts[edge], verts[(edge + 1) % ne]
    rows = np.arange(len(angles))
    if len(mids) == 0:
        data = [(v0, 1 - xi), (v1, xi)]
    else:
        tm = ang(mids)
        mid_of_edge = np.empty(ne, int)
        mid_of_edge[np.minimum(np.floor(np.mod(tm - tv[0], 2 * np.pi) / step).astype(int),
                               ne - 1)] = mids
        data = [(v0, (1 - xi) * (1 - 2 * xi)), (v1, xi * (2 * xi - 1)),
                (mid_of_edge[edge], 4 * xi * (1 - xi))]
    cols = np.concatenate([d[0] for d in data])
    vals = np.concatenate([d[1] for d in data])
    W = sp.csr_matrix((vals, (np.tile(rows, len(data)), cols)),
                      shape=(len(angles), len(points)))
    W.eliminate_zeros()
    return W


def _read(case: Case):
    paths = mesh_stage.outputs(case)
    meshes = [read_msh(p) for p in paths]
    for sector, full, path in ((meshes[0], meshes[1], paths[1]),
                               (meshes[2], meshes[3], paths[3])):
        expect = full_mesh(sector)
        if (expect.points.shape != full.points.shape
                or np.abs(expect.points - full.points).max() > 1e-12):
            raise DamagedFileError(f"{path}: not the full mesh of its sector (rerun the mesh "
                                   "stage)")
    return meshes


def _solve(sector, case: Case, material: Material, ks, clamp, progress):
    k = case.model.nodal_diameter
    if case.fem.sector:
        bar = _bar(progress)(f"modes {'disk' if clamp else 'casing'}")
        return cyclic_modes(sector, material=material, ks=ks, k=k, clamp=clamp, progress=bar)
    return full_annulus_modes(sector, material=material, ks=ks, k=k, clamp=clamp)


def _structure(name, case, full, result, *, angles, nodes, radius, interpolation, damping,
               extra, families, mode_sets) -> StructureModes:
    ndof = 2 * len(full.points)
    radial, tangential = interface_operators(nodes, angles, ndof)
    material = case.disk if name == "disk" else case.casing
    rec = recovery(full.points, full.cells, young=material.young, poisson=material.poisson,
                   nodes=_stress_points(name, case, full))
    at = full.points[rec.nodes]
    where = np.mod(np.arctan2(at[:, 1], at[:, 0]), 2 * np.pi)
    disp = result.pair.reshape(-1, 2, 2)
    i_k = int(np.flatnonzero(result.ks == result.k)[0])
    info = dict(result.info, element_order=full.order, nodes=len(full.points),
                seconds=", ".join(f"{k} {v:.3g}" for k, v in result.seconds.items()), **extra)
    return StructureModes(
        name=name, model="fem", ks=result.ks, frequencies=result.omega[:, 0].copy(),
        k=result.k, omega=result.omega[i_k].copy(), damping=float(damping), pair=result.pair,
        angles=angles, radius=float(radius), interpolation=interpolation, radial_op=radial,
        tangential_op=tangential, mass=result.mass, stiffness=result.stiffness,
        points=full.points, cells=full.cells[:, :3].copy(), pair_displacement=disp,
        stress_op=rec.stress, stress_angles=where, stress_radii=np.hypot(at[:, 0], at[:, 1]),
        rotation_op=rec.rotation, rotation_angles=where,
        families=families, mode_sets=mode_sets, info=info)


def _stress_points(name: str, case: Case, full) -> np.ndarray:
    """The structure's recovery points: the casing's boundary vertices; the disk's on the
    blades, from one blade element above the root. The disk's hub clamp, shanks and links
    are the fitted stand-in for the beam model's root springs (docs/fem.md): their stresses
    are no part's of an engine, and the clamp's corners, like the blade roots' sharp corners,
    are singular (the value there grows without bound as the mesh is refined; a real root's
    fillet sets its concentration)."""
    nodes = boundary_vertices(full.cells)
    if name == "casing":
        return nodes
    d = case.disk
    radius = np.hypot(*full.points[nodes].T)
    on_blades = nodes[radius >= d.tip_radius - d.blade_length + case.fem.blade_mesh_size]
    if not on_blades.size:
        raise CaseError(case.path, "fem.blade_mesh_size", "expected less than "
                        f"disk.blade_length = {d.blade_length:g} m (the blades' stress points "
                        f"start one blade element above the root), got "
                        f"{case.fem.blade_mesh_size:g}")
    return on_blades


def _families(sector, material, clamp, ks, count, progress) -> np.ndarray:
    """(len(ks), count) the lowest ``count`` frequencies of each k (pairs counted once)."""
    table = diameter_frequencies(sector, material=material, clamp=clamp, diameters=ks,
                                 count=count, progress=progress)
    return np.array([table[k] for k in ks])


def _mode_sets(case: Case, which: str, sector, material, *, clamp, interface=None,
               interface_nodes=(), progress=None) -> dict:
    """The precomputed sets of ``rom.basis`` (rom.bases reads them): the Craig-Bampton basis,
    or eigenmodes up to rom.max_frequency; none for the pair."""
    r, n = case.rom, sector.n_sectors
    basis = r.built  # 'auto': craig-bampton
    every = range(0, n // 2 + 1)
    if basis == "pair":
        return {}
    if basis == "craig-bampton" and which == "disk":
        b = craig_bampton(sector, material=material, clamp=clamp, interface=interface,
                          diameters=every, interface_nodes=interface_nodes,
                          fixed_interface_frequency=r.fixed_interface_frequency,
                          progress=progress)
        return {"craig-bampton": ModeSet("craig-bampton", b.vectors, b.omega, b.nd, n)}
    # the casing of craig-bampton: its contact face is not condensed (its constraint modes
    # reach through the ring's thickness, ~5e6 rad/s); every mode up to casing_max_frequency
    top = r.casing_max_frequency if basis == "craig-bampton" else r.max_frequency
    b = diameter_modes(sector, material=material, clamp=clamp, diameters=every,
                       max_frequency=top, progress=progress)
    kind = "craig-bampton" if basis == "craig-bampton" else "eigen"
    return {kind: ModeSet(kind, b.vectors, b.omega, b.nd, n, top)}


def compute(case: Case, *, progress: bool = False) -> tuple[StructureModes, StructureModes]:
    """(disk, casing) modes of the 2D model for ``case``.

    Frequency tables: disk k = 1 .. (N - 1) // 2 (the pairs), casing k = 2 ..
    model.casing_max_k; the retained pair is k = model.nodal_diameter.
    """
    d, c, f = case.disk, case.casing, case.fem
    ds, df, cs, cf = _read(case)
    disk_mat = Material(young=d.young, poisson=d.poisson, density=d.density, width=d.width)
    casing_mat = Material(young=c.young, poisson=c.poisson, density=c.density, width=c.width)
    disk_ks = range(1, (d.n_blades - 1) // 2 + 1)
    casing_ks = range(2, case.model.casing_max_k + 1)
    disk_res = _solve(ds, case, disk_mat, disk_ks, "hub", progress)
    casing_res = _solve(cs, case, casing_mat, casing_ks, None, progress)
    # disk interface: the blade tips, in blade order (full_mesh keeps sector order)
    tips = df.groups["tips"]
    theta = 2 * np.pi * np.arange(d.n_blades) / d.n_blades
    expected = d.tip_radius * np.stack([np.cos(theta), np.sin(theta)], 1)
    if np.abs(df.points[tips] - expected).max() > 1e-9:
        raise ValueError("disk mesh: the tip nodes are not at (R_b, theta_j)")
    # casing interface: equally spaced points of the inner face, FE field interpolated
    n_pts = f.casing_interface_points
    if not n_pts > 2 * case.model.nodal_diameter:
        raise CaseError(case.path, "fem.casing_interface_points", "expected more than 2 "
                        f"model.nodal_diameter = {2 * case.model.nodal_diameter}, got {n_pts}")
    phi = 2 * np.pi * np.arange(n_pts) / n_pts
    weights = face_interpolation(cf.points, cf.cells, cf.groups["contact"], phi)
    sizes = {"disk": f"disk {f.disk_mesh_size:g} m, blade {f.blade_mesh_size:g} m",
             "casing": f"{f.casing_mesh_size:g} m, {f.casing_sectors} sectors"}
    bar = _bar(progress)
    disk_rows = sp.vstack(interface_operators(tips, theta, 2 * len(df.points)), format="csr")
    disk_sets = _mode_sets(case, "disk", ds, disk_mat, clamp="hub", interface=disk_rows,
                           interface_nodes=ds.groups["tips"], progress=bar("disk basis"))
    casing_sets = _mode_sets(case, "casing", cs, casing_mat, clamp=None,
                             progress=bar("casing basis"))
    count = f.family_modes
    disk = _structure("disk", case, df, disk_res, angles=theta, nodes=tips,
                      radius=d.tip_radius, interpolation="points", damping=d.damping,
                      extra={"mesh": sizes["disk"], "clamped": "hub"},
                      families=_families(ds, disk_mat, "hub", disk_ks, count,
                                         bar("disk families")), mode_sets=disk_sets)
    casing = _structure("casing", case, cf, casing_res, angles=phi, nodes=weights,
                        radius=case.casing.radius - case.casing.thickness / 2,
                        interpolation="fourier", damping=c.damping,
                        extra={"mesh": sizes["casing"], "clamped": "none (free)"},
                        families=_families(cs, casing_mat, None, casing_ks, count,
                                           bar("casing families")), mode_sets=casing_sets)
    return disk, casing


def _bar(progress: bool):
    """desc -> a progress wrapper of an iterable of nodal diameters (or None)."""
    def make(desc):
        if progress is not True:  # bars on a terminal only
            return None
        from tqdm import tqdm
        return lambda it: tqdm(it, desc=desc, unit="k")
    return make
