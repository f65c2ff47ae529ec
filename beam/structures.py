"""Assembly of the bladed disk and of the casing ring (docs/model.md 3.1), sparse.

Both structures are numbered sector by sector with each sector's dof in its own rotated frame,
so that their matrices are block-circulant (``beam.cyclic``):

- bladed disk: sector j is blade j, its ``n_nodes`` nodes from root to tip, dof
  (u_x', u_y', gamma) per node in the blade frame turned by theta_j = 2 pi j / N (x' radial and
  y' tangential at the tip, which sits at (R_b, theta_j)). The blade is a chain of straight
  frame elements through the points of ``meshing.blade_line``. Each root is held to the shaft
  by a radial, a tangential and a rotational spring (radial and tangential at the root's own
  angle) and to the next blade's root by a spring along the chord between the two roots
  (tangential at the mid angle): 1/2 k_c ((u_{j+1} - u_j) . e)^2.
- casing: sector i is node i at angle 2 pi i / n_el of the ring of radius R_c, dof
  (u, du/dxi, v, dv/dxi) (tangential, radial, xi the arc length); free.

Stress recovery (``stress_op``, docs/model.md 3.5): the axial stress of the two outer fibres,
sigma = E (eps +- c kappa) with c half the thickness, eps the membrane strain and kappa the
change of curvature of beam.elements, at the stress points: each blade's root (its first
element at s = 0, where a tip load's moment is largest) and each ring node (the curvature of
the two elements that meet there averaged: the C1 elements' curvature jumps at a node).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from beam.elements import frame_global, frame_rotation, hermite, ring_element
from meshing.geometry import BladedDisk, Casing, blade_angles, blade_line

__all__ = ["BeamStructure", "blade_matrices", "bladed_disk", "ring", "ring_stress",
           "root_stress_rows", "DOF_PER_BLADE_NODE", "DOF_PER_RING_NODE"]

DOF_PER_BLADE_NODE = 3
DOF_PER_RING_NODE = 4


@dataclass(frozen=True)
class BeamStructure:
    """An assembled beam structure and its interface and plot operators.

    Parameters
    ----------
    name : "disk" or "casing".
    stiffness, mass : (ndof, ndof) sparse, block-circulant over ``n_sectors``.
    n_sectors : N (blades) or n_el (ring nodes).
    angles : (n,) rad, interface points (blade tips / ring nodes).
    radius : m, their radius at rest.
    radial_op, tangential_op : (n, ndof) sparse, dof -> radial / tangential displacement (m).
    radial_slope_op, tangential_slope_op : (n, ndof) sparse or None, dof -> d/ds (m per unit
        s, s the element's path variable in [0, 1]); ring only.
    reference_dofs : sector dof indices (radial, tangential) of the interface point of sector 0,
        used to orient mode pairs.
    stress_op : (r, ndof) sparse, dof -> axial fibre stress (Pa) at the stress points, two
        rows per point (fibres +c and -c); stress_angles : (r,) rad, the points' angles
        (blade j's root: theta_j, rotating frame; ring node i: its angle, fixed frame);
        stress_radii : (r,) m, their radii at rest.
    rotation_op : (r', ndof) sparse, dof -> the rotation of the section (rad) at every node
        (blades: gamma; ring: u/R - dv/dxi, counter-clockwise positive, kappa = d/dxi of it);
        rotation_angles : (r',) rad, as stress_angles.
    points : (p, 2) m, plot points at rest; cells : (c, 2) int, plot line cells.
    displacement_op : (2 p, ndof) sparse, dof -> x, y displacement of the plot points
        (rows 2i, 2i + 1).
    info : provenance strings.
    """

    name: str
    stiffness: sp.csr_matrix
    mass: sp.csr_matrix
    n_sectors: int
    angles: np.ndarray
    radius: float
    radial_op: sp.csr_matrix
    tangential_op: sp.csr_matrix
    reference_dofs: tuple[int, int]
    points: np.ndarray
    cells: np.ndarray
    displacement_op: sp.csr_matrix
    radial_slope_op: sp.csr_matrix | None = None
    tangential_slope_op: sp.csr_matrix | None = None
    stress_op: sp.csr_matrix | None = None
    stress_angles: np.ndarray | None = None
    stress_radii: np.ndarray | None = None
    rotation_op: sp.csr_matrix | None = None
    rotation_angles: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        ndof = self.stiffness.shape[0]
        if self.stiffness.shape != (ndof, ndof) or self.mass.shape != (ndof, ndof):
            raise ValueError("stiffness and mass must be square and of one size")
        if ndof % self.n_sectors:
            raise ValueError("ndof must be a multiple of n_sectors")
        n = self.angles.shape[0]
        for op in (self.radial_op, self.tangential_op, self.radial_slope_op,
                   self.tangential_slope_op):
            if op is not None and op.shape != (n, ndof):
                raise ValueError(f"interface operators must be {(n, ndof)}, got {op.shape}")
        if self.displacement_op.shape != (2 * self.points.shape[0], ndof):
            raise ValueError("displacement_op must be (2 n_points, ndof)")
        for what in ("stress", "rotation"):
            op, angles = getattr(self, f"{what}_op"), getattr(self, f"{what}_angles")
            if (op is None) != (angles is None) or (
                    op is not None and op.shape != (angles.shape[0], ndof)):
                raise ValueError(f"{what}_op must be (r, ndof) with r {what}_angles, or both "
                                 "None")
        if self.stress_radii is not None and (self.stress_angles is None or
                                              self.stress_radii.shape !=
                                              self.stress_angles.shape):
            raise ValueError("stress_radii must be shaped as stress_angles")

    @property
    def ndof(self) -> int:
        return self.stiffness.shape[0]

    @property
    def sector_dofs(self) -> int:
        return self.ndof // self.n_sectors


def _rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def blade_matrices(disk: BladedDisk, *, n_nodes: int, young: float,
                   density: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stiffness and mass of one free blade in the frame of blade 0 (tip on the x axis).

    Parameters
    ----------
    disk : the geometry (blade line, thickness h_b, width w).
    n_nodes : nodes from root (0) to tip (n_nodes - 1), equally spaced in radius.
    young, density : E (Pa), rho (kg/m^3).

    Returns
    -------
    k, m : (3 n_nodes, 3 n_nodes), dof (u_x, u_y, gamma) node by node.
    nodes : (n_nodes, 2) m, node coordinates.
    """
    if n_nodes < 2:
        raise ValueError(f"a blade needs at least 2 nodes, got {n_nodes}")
    nodes = blade_line(disk, np.linspace(0.0, 1.0, n_nodes), 0.0)
    area = disk.blade_thickness * disk.width
    inertia = disk.width * disk.blade_thickness**3 / 12
    nd = DOF_PER_BLADE_NODE * n_nodes
    k = np.zeros((nd, nd))
    m = np.zeros((nd, nd))
    for e in range(n_nodes - 1):
        ke, me = frame_global(nodes[e], nodes[e + 1], young=young, area=area,
                              inertia=inertia, density=density)
        idx = slice(3 * e, 3 * e + 6)
        k[idx, idx] += ke
        m[idx, idx] += me
    return k, m, nodes


def _fibres(membrane: np.ndarray, curvature: np.ndarray, young: float,
            half: float) -> np.ndarray:
    """(2, ...) the fibre stresses E (eps + c kappa), E (eps - c kappa) of strain rows."""
    return young * np.stack([membrane + half * curvature, membrane - half * curvature])


def root_stress_rows(nodes: np.ndarray, *, young: float, thickness: float) -> np.ndarray:
    """(2, 6) rows: the dof (u_x, u_y, gamma) of a blade's first two nodes (its frame) -> the
    axial stress of its two fibres at the root (Pa): eps = du/dx, kappa = d2v/dx2 of the first
    element in its own axes (beam.elements.frame_local), at s = 0."""
    d = nodes[1] - nodes[0]
    length = float(np.hypot(*d))
    t = frame_rotation(float(np.arctan2(d[1], d[0])))
    _, _, ddn = hermite(np.zeros(1), length)
    eps = np.array([-1.0 / length, 0, 0, 1.0 / length, 0, 0])
    kap = np.zeros(6)
    kap[[1, 2, 4, 5]] = ddn[0]
    return _fibres(eps @ t, kap @ t, young, thickness / 2)


def bladed_disk(disk: BladedDisk, *, n_nodes: int, young: float, density: float,
                root_radial: float, root_tangential: float, root_rotational: float,
                coupling: float) -> BeamStructure:
    """The bladed disk: N blades on the spring network (module docstring).

    Parameters
    ----------
    disk : the geometry.
    n_nodes : nodes per blade (the paper's 10).
    young, density : blade material, E (Pa), rho (kg/m^3).
    root_radial, root_tangential : root-to-shaft springs (N/m).
    root_rotational : root-to-shaft rotational spring (N m/rad).
    coupling : root-to-next-root spring along their chord (N/m).
    """
    nblades = disk.n_blades
    kb, mb, nodes = blade_matrices(disk, n_nodes=n_nodes, young=young, density=density)
    nb = kb.shape[0]
    ndof = nblades * nb
    a = disk.sector_angle
    delta = float(np.arctan2(nodes[0, 1], nodes[0, 0]))  # root angle in the blade frame
    e_r = np.array([np.cos(delta), np.sin(delta)])
    e_t = np.array([-np.sin(delta), np.cos(delta)])
    ground = np.zeros((nb, nb))
    ground[:2, :2] = root_radial * np.outer(e_r, e_r) + root_tangential * np.outer(e_t, e_t)
    ground[2, 2] = root_rotational
    eye = sp.identity(nblades, format="csr")
    stiffness = sp.kron(eye, sp.csr_matrix(kb + ground))
    mass = sp.kron(eye, sp.csr_matrix(mb))
    # chord spring between root j and root j+1, direction e_theta at the mid angle
    ej = np.array([-np.sin(delta + a / 2), np.cos(delta + a / 2)])  # in blade j's frame
    en = np.array([-np.sin(delta - a / 2), np.cos(delta - a / 2)])  # in blade j+1's frame
    rows, cols, vals = [], [], []
    for j in range(nblades):
        dj = [j * nb, j * nb + 1]
        dn = [((j + 1) % nblades) * nb, ((j + 1) % nblades) * nb + 1]
        g = np.concatenate([-ej, en])
        idx = dj + dn
        block = coupling * np.outer(g, g)
        for p in range(4):
            for q in range(4):
                rows.append(idx[p])
                cols.append(idx[q])
                vals.append(block[p, q])
    stiffness = (stiffness + sp.csr_matrix((vals, (rows, cols)), shape=(ndof, ndof))).tocsr()
    mass = sp.csr_matrix(mass)

    theta = blade_angles(nblades)
    tip = 3 * (n_nodes - 1)
    radial = sp.csr_matrix((np.ones(nblades), (np.arange(nblades), np.arange(nblades) * nb
                                               + tip)), shape=(nblades, ndof))
    tangential = sp.csr_matrix((np.ones(nblades), (np.arange(nblades),
                                                   np.arange(nblades) * nb + tip + 1)),
                               shape=(nblades, ndof))
    # plot: blade nodes in the global frame, blade lines and the root chords
    points = np.concatenate([nodes @ _rotation(t).T for t in theta])
    blade_cells = [[j * n_nodes + e, j * n_nodes + e + 1] for j in range(nblades)
                   for e in range(n_nodes - 1)]
    root_cells = [[j * n_nodes, ((j + 1) % nblades) * n_nodes] for j in range(nblades)]
    cells = np.array(blade_cells + root_cells, dtype=np.int64)
    rows, cols, vals = [], [], []
    for j, t in enumerate(theta):
        rot = _rotation(t)
        for i in range(n_nodes):
            p = j * n_nodes + i
            for r in range(2):
                for c in range(2):
                    rows.append(2 * p + r)
                    cols.append(j * nb + 3 * i + c)
                    vals.append(rot[r, c])
    disp = sp.csr_matrix((vals, (rows, cols)), shape=(2 * points.shape[0], ndof))
    # stress at each root: blade j's first six dof
    root = root_stress_rows(nodes, young=young, thickness=disk.blade_thickness)
    rows = np.repeat(np.arange(2 * nblades), 6)
    cols = (np.arange(nblades)[:, None, None] * nb + np.arange(6)).repeat(2, axis=1).ravel()
    stress = sp.csr_matrix((np.tile(root, (nblades, 1)).ravel(), (rows, cols)),
                           shape=(2 * nblades, ndof))
    info = {"discretisation": f"{nblades} blades x {n_nodes} nodes x 3 dof, "
                              f"{n_nodes - 1} Euler-Bernoulli elements per blade",
            "springs": f"root radial {root_radial:g} N/m, tangential {root_tangential:g} N/m, "
                       f"rotational {root_rotational:g} N m/rad, coupling {coupling:g} N/m"}
    return BeamStructure(name="disk", stiffness=stiffness, mass=mass, n_sectors=nblades,
                         angles=theta, radius=disk.tip_radius, radial_op=radial,
                         tangential_op=tangential, reference_dofs=(tip, tip + 1),
                         points=points, cells=cells, displacement_op=disp,
                         stress_op=stress, stress_angles=np.repeat(theta, 2),
                         stress_radii=np.full(2 * nblades, float(np.hypot(*nodes[0]))),
                         rotation_op=sp.csr_matrix(
                             (np.ones(nblades * n_nodes),
                              (np.arange(nblades * n_nodes),
                               (np.arange(nblades)[:, None] * nb
                                + 3 * np.arange(n_nodes) + 2).ravel())),
                             shape=(nblades * n_nodes, ndof)),
                         rotation_angles=np.repeat(theta, n_nodes), info=info)


def ring(casing: Casing, *, n_elements: int, young: float, density: float,
         plot_subdivisions: int = 4) -> BeamStructure:
    """The free casing ring of curved Hermite elements (module docstring).

    Parameters
    ----------
    casing : the geometry (mean radius R_c, thickness h_c, width w).
    n_elements : number of equal elements (the paper's 40).
    young, density : E (Pa), rho (kg/m^3).
    plot_subdivisions : plot points per element.
    """
    if n_elements < 3:
        raise ValueError(f"the ring needs at least 3 elements, got {n_elements}")
    radius = casing.radius
    dth = 2 * np.pi / n_elements
    lo = radius * dth
    area = casing.thickness * casing.width
    inertia = casing.width * casing.thickness**3 / 12
    ke, me = ring_element(radius=radius, angle=dth, young=young, area=area, inertia=inertia,
                          density=density)
    nd = DOF_PER_RING_NODE
    ndof = nd * n_elements
    rows, cols, kv, mv = [], [], [], []
    for e in range(n_elements):
        idx = np.r_[nd * e:nd * e + nd, nd * ((e + 1) % n_elements) + np.arange(nd)]
        rr, cc = np.meshgrid(idx, idx, indexing="ij")
        rows.append(rr.ravel())
        cols.append(cc.ravel())
        kv.append(ke.ravel())
        mv.append(me.ravel())
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    stiffness = sp.csr_matrix((np.concatenate(kv), (rows, cols)), shape=(ndof, ndof))
    mass = sp.csr_matrix((np.concatenate(mv), (rows, cols)), shape=(ndof, ndof))

    n = np.arange(n_elements)
    angles = dth * n

    def pick(offset, scale=1.0):
        return sp.csr_matrix((np.full(n_elements, scale), (n, nd * n + offset)),
                             shape=(n_elements, ndof))

    # plot points: plot_subdivisions per element, Hermite interpolation of u and v
    s = np.arange(plot_subdivisions) / plot_subdivisions
    h, _, _ = hermite(s, lo)
    rows, cols, vals = [], [], []
    pts = []
    for e in range(n_elements):
        dofs = np.r_[nd * e:nd * e + nd, nd * ((e + 1) % n_elements) + np.arange(nd)]
        for q, sq in enumerate(s):
            p = e * plot_subdivisions + q
            th = (e + sq) * dth
            pts.append(radius * np.array([np.cos(th), np.sin(th)]))
            er = np.array([np.cos(th), np.sin(th)])
            et = np.array([-np.sin(th), np.cos(th)])
            hu = np.zeros(8)
            hv = np.zeros(8)
            hu[[0, 1, 4, 5]] = h[q]
            hv[[2, 3, 6, 7]] = h[q]
            for r in range(2):
                for c in range(8):
                    val = et[r] * hu[c] + er[r] * hv[c]
                    if val != 0.0:
                        rows.append(2 * p + r)
                        cols.append(dofs[c])
                        vals.append(val)
    points = np.array(pts)
    npts = points.shape[0]
    disp = sp.csr_matrix((vals, (rows, cols)), shape=(2 * npts, ndof))
    cells = np.stack([np.arange(npts), (np.arange(npts) + 1) % npts], axis=1)
    stress = ring_stress(radius, dth, n_elements, young=young, thickness=casing.thickness)
    info = {"discretisation": f"{n_elements} curved Hermite ring elements x 4 dof per node"}
    return BeamStructure(name="casing", stiffness=stiffness, mass=mass, n_sectors=n_elements,
                         angles=angles, radius=radius, radial_op=pick(2),
                         tangential_op=pick(0), radial_slope_op=pick(3, lo),
                         tangential_slope_op=pick(1, lo), reference_dofs=(2, 0),
                         points=points, cells=cells, displacement_op=disp,
                         stress_op=stress, stress_angles=np.repeat(angles, 2),
                         stress_radii=np.full(2 * n_elements, radius),
                         rotation_op=(pick(0, 1.0 / radius) - pick(3)).tocsr(),
                         rotation_angles=angles, info=info)


def ring_stress(radius: float, angle: float, n_elements: int, *, young: float,
                thickness: float) -> sp.csr_matrix:
    """(2 n_el, 4 n_el) dof -> the two fibre stresses (Pa) at each ring node: the membrane
    strain eps = du/dxi + v/R and the change of curvature kappa = (1/R) du/dxi - d2v/dxi2
    (beam.elements), kappa the mean of the two elements that meet at the node."""
    lo = radius * angle
    n, dn, ddn = hermite(np.array([0.0, 1.0]), lo)
    iu, iv = [0, 1, 4, 5], [2, 3, 6, 7]
    eps, kap = np.zeros((2, 8)), np.zeros((2, 8))  # element rows at s = 0 and s = 1
    eps[:, iu], eps[:, iv] = dn, n / radius
    kap[:, iu], kap[:, iv] = dn / radius, -ddn
    nd = DOF_PER_RING_NODE
    rows, cols, vals = [], [], []
    for i in range(n_elements):
        after = np.r_[nd * i:nd * i + nd, nd * ((i + 1) % n_elements) + np.arange(nd)]
        before = np.r_[nd * ((i - 1) % n_elements) + np.arange(nd), nd * i:nd * i + nd]
        e = np.zeros(4 * n_elements)
        c = np.zeros(4 * n_elements)
        np.add.at(e, after, eps[0])  # the membrane strain is the same from both sides
        np.add.at(c, after, 0.5 * kap[0])
        np.add.at(c, before, 0.5 * kap[1])
        for f, row in enumerate(_fibres(e, c, young, thickness / 2)):
            hit = np.flatnonzero(row)
            rows.append(np.full(hit.size, 2 * i + f))
            cols.append(hit)
            vals.append(row[hit])
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(2 * n_elements, nd * n_elements))
