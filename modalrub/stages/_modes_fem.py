"""The ``modes`` stage for the 2D continuum model (``model = "fem"``).

Reads the meshes of the ``mesh`` stage, computes the lowest pair of each nodal diameter with
dolfinx + SLEPc (``fem``: one cyclic sector per k, or the full annulus when
``fem.sector = false``) and returns them as ``rom.StructureModes`` on the full 360 deg mesh:
- disk: clamped at the hub; interface = the N blade-tip points (the mid-points of the tip
  edges, blade j at theta_j = 2 pi j / N), radial / tangential in the polar frame there;
- casing: free (its three rigid-body modes never enter: the cyclic problems with k >= 2 have
  none); interface = the vertices of the inner face (the contact surface, radius
  R_c - h_c / 2), equally spaced, "fourier" interpolation.
Mass and stiffness are the full-mesh matrices, clamped dofs decoupled (unit mass, zero
stiffness), so that physical-coordinate corrections and full-order runs can use them.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from fem import Material, cyclic_modes, full_annulus_modes
from meshing.mesh import full_mesh, read_msh
from modalrub.schema import Case
from modalrub.stages import mesh as mesh_stage
from rom import StructureModes

__all__ = ["compute", "interface_operators"]


def interface_operators(nodes: np.ndarray, angles: np.ndarray, ndof: int
                        ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """(n, ndof) radial and tangential displacement at nodes seen at polar angles ``angles``.

    u_r = cos(t) u_x + sin(t) u_y, u_t = -sin(t) u_x + cos(t) u_y (dof 2 i + c).
    """
    n = len(nodes)
    rows = np.repeat(np.arange(n), 2)
    cols = (2 * nodes[:, None] + np.arange(2)).ravel()
    c, s = np.cos(angles), np.sin(angles)
    radial = sp.csr_matrix((np.stack([c, s], 1).ravel(), (rows, cols)), shape=(n, ndof))
    tangential = sp.csr_matrix((np.stack([-s, c], 1).ravel(), (rows, cols)), shape=(n, ndof))
    return radial, tangential


def _read(case: Case):
    paths = mesh_stage.outputs(case)
    meshes = [read_msh(p) for p in paths]
    for sector, full, path in ((meshes[0], meshes[1], paths[1]),
                               (meshes[2], meshes[3], paths[3])):
        expect = full_mesh(sector)
        if (expect.points.shape != full.points.shape
                or np.abs(expect.points - full.points).max() > 1e-12):
            raise ValueError(f"{path}: not the full mesh of its sector (rerun the mesh stage)")
    return meshes


def _solve(sector, case: Case, material: Material, ks, clamp, progress):
    k = case.model.nodal_diameter
    if case.fem.sector:
        bar = None
        if progress:
            from tqdm import tqdm

            def bar(it):
                return tqdm(it, desc=f"modes {'disk' if clamp else 'casing'}", unit="k")
        return cyclic_modes(sector, material=material, ks=ks, k=k, clamp=clamp, progress=bar)
    return full_annulus_modes(sector, material=material, ks=ks, k=k, clamp=clamp)


def _structure(name, case, full, result, *, angles, nodes, radius, interpolation, damping,
               extra) -> StructureModes:
    ndof = 2 * len(full.points)
    radial, tangential = interface_operators(nodes, angles, ndof)
    disp = result.pair.reshape(-1, 2, 2)
    i_k = int(np.flatnonzero(result.ks == result.k)[0])
    info = dict(result.info, element_order=full.order, nodes=len(full.points),
                seconds=", ".join(f"{k} {v:.3g}" for k, v in result.seconds.items()), **extra)
    return StructureModes(
        name=name, model="fem", ks=result.ks, frequencies=result.omega[:, 0].copy(),
        k=result.k, omega=result.omega[i_k].copy(), damping=float(damping), pair=result.pair,
        angles=angles, radius=float(radius), interpolation=interpolation, radial_op=radial,
        tangential_op=tangential, mass=result.mass, stiffness=result.stiffness,
        points=full.points, cells=full.cells[:, :3].copy(), pair_displacement=disp, info=info)


def compute(case: Case, *, progress: bool = False) -> tuple[StructureModes, StructureModes]:
    """(disk, casing) modes of the 2D model for ``case``.

    Frequency tables: disk k = 1 .. (N - 1) // 2 (the pairs), casing k = 2 ..
    model.casing_max_k; the retained pair is k = model.nodal_diameter.
    """
    d, c, f = case.disk, case.casing, case.fem
    ds, df, cs, cf = _read(case)
    disk_mat = Material(young=d.young, poisson=d.poisson, density=d.density, width=d.width)
    casing_mat = Material(young=c.young, poisson=c.poisson, density=c.density, width=c.width)
    disk_res = _solve(ds, case, disk_mat, range(1, (d.n_blades - 1) // 2 + 1), "hub", progress)
    casing_res = _solve(cs, case, casing_mat, range(2, case.model.casing_max_k + 1), None,
                        progress)
    # disk interface: the blade tips, in blade order (full_mesh keeps sector order)
    tips = df.groups["tips"]
    theta = 2 * np.pi * np.arange(d.n_blades) / d.n_blades
    expected = d.tip_radius * np.stack([np.cos(theta), np.sin(theta)], 1)
    if np.abs(df.points[tips] - expected).max() > 1e-9:
        raise ValueError("disk mesh: the tip nodes are not at (R_b, theta_j)")
    # casing interface: inner-face vertices, sorted by angle, equally spaced
    contact = cf.groups["contact"]
    vertices = np.unique(cf.cells[:, :3])
    contact = np.intersect1d(contact, vertices)
    phi = np.mod(np.arctan2(cf.points[contact, 1], cf.points[contact, 0]), 2 * np.pi)
    order = np.argsort(phi)
    contact, phi = contact[order], phi[order]
    step = 2 * np.pi / len(phi)
    if np.abs(np.diff(phi) - step).max() > 1e-9:
        raise ValueError("casing mesh: the contact-surface vertices are not equally spaced")
    sizes = {"disk": f"disk {f.disk_mesh_size:g} m, blade {f.blade_mesh_size:g} m",
             "casing": f"{f.casing_mesh_size:g} m, {f.casing_sectors} sectors"}
    disk = _structure("disk", case, df, disk_res, angles=theta, nodes=tips,
                      radius=d.tip_radius, interpolation="points", damping=d.damping,
                      extra={"mesh": sizes["disk"], "clamped": "hub"})
    casing = _structure("casing", case, cf, casing_res, angles=phi, nodes=contact,
                        radius=case.casing.radius - case.casing.thickness / 2,
                        interpolation="fourier", damping=c.damping,
                        extra={"mesh": sizes["casing"], "clamped": "none (free)"})
    return disk, casing
