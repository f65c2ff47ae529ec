"""The modes of one structure, as the ``modes`` stage writes them (out/modes/<name>.npz).

Whatever the structural model (the beam model or the 2D continuum), the ``modes`` stage hands
the rest of the pipeline one :class:`StructureModes` per structure: the frequency table by
nodal diameter, the retained k-nodal-diameter pair (mass-normalised, not yet oriented), the
linear operators that sample a dof vector at the contact interface, optionally the mass and
stiffness matrices (the beam model gives them: the physical contact correction and the
full-order reference need them), and what a plot needs to draw the mode shapes.

Frames (docs/model.md 3.1, 4.1): the disk's interface points are the N blade tips, angles in the
rotating frame; the casing's are points of its contact line, angles in the fixed frame.
Radial displacement is positive outward, tangential positive counter-clockwise.

Interpolation rules along the casing (``interpolation``):
- ``"points"``: values only at the points (the disk's blade tips);
- ``"hermite"``: the points are the nodes of curved-beam elements of equal length; between
  nodes i and i+1, with s in [0, 1], a field is the cubic Hermite interpolant of the nodal
  values and of the nodal derivatives d/ds given by the ``*_slope`` operators (units: m per
  unit of s, i.e. already multiplied by the element length);
- ``"fourier"``: equally spaced points of a smooth periodic field, interpolated by its
  trigonometric (FFT) interpolant.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from rom.files import read_npz, write_npz

__all__ = ["ModeSet", "StructureModes", "check_recovery", "read_modes", "write_modes",
           "FORMAT_VERSION"]

FORMAT_VERSION = 1
_INTERPOLATIONS = ("points", "hermite", "fourier")
_OPERATORS = ("radial_op", "tangential_op", "radial_slope_op", "tangential_slope_op",
              "mass", "stiffness", "stress_op", "rotation_op")
# the recovery points' arrays (each (P,) or None)
_RECOVERY = ("stress_angles", "stress_radii", "rotation_angles")


def check_recovery(rows, angles, radii, columns: int, what: str) -> str | None:
    """What is wrong with recovery rows (r, columns) at P points of ``angles`` (and
    ``radii``), or None: r = P (one row per point: a beam's fibre stress, a rotation) or
    r = 3 P for a stress (s_xx, s_yy, s_xy per point, plane stress); both or neither given."""
    if rows is None or angles is None:
        return None if rows is None and angles is None and radii is None else \
            f"{what} and {what}_angles must be given together"
    p = np.shape(angles)[0] if np.ndim(angles) == 1 else -1
    allowed = (p, 3 * p) if what == "stress" else (p,)
    if p < 1 or rows.shape[0] not in allowed or rows.shape[1] != columns:
        return (f"{what} must be ({' or '.join(f'{a}' for a in allowed)}, {columns}) rows "
                f"for {p} {what}_angles, got {rows.shape}")
    if radii is not None and np.shape(radii) != (p,):
        return f"{what}_radii must be ({p},), got {np.shape(radii)}"
    return None


@dataclass(frozen=True)
class ModeSet:
    """Modes of one structure that the modes stage computed for a basis kind (the 2D model's
    cyclic sector solves, ``fem.bases``), so that ``rom.bases`` need not solve the structure.

    kind : "craig-bampton" (the basis itself) or "eigen" (eigenmodes of every nodal diameter
    up to ``top``, from which 'cutoff' and 'family' take theirs); vectors : (ndof, m)
    mass-orthonormal, K-diagonal; omega : (m,) rad/s ascending; nd : (m,) nodal diameters;
    sectors : the structure's number of cyclic sectors (nodal diameters 0 .. sectors / 2);
    top : rad/s, the set holds every mode of its nodal diameters up to this frequency (eigen).
    """

    kind: str
    vectors: np.ndarray
    omega: np.ndarray
    nd: np.ndarray
    sectors: int
    top: float = np.inf

    def __post_init__(self):
        m = self.omega.shape[0]
        if self.kind not in ("craig-bampton", "eigen"):
            raise ValueError(f"ModeSet: kind must be 'craig-bampton' or 'eigen', got "
                             f"{self.kind!r}")
        if self.vectors.ndim != 2 or self.vectors.shape[1] != m or self.nd.shape != (m,):
            raise ValueError(f"ModeSet({self.kind!r}): {self.vectors.shape} vectors, {m} "
                             f"frequencies, {self.nd.shape} nodal diameters")


@dataclass(frozen=True)
class StructureModes:
    """Modes of one structure.

    Parameters
    ----------
    name : "disk" or "casing".
    model : "beam" or "fem".
    ks : (m,) nodal diameters of the frequency table.
    frequencies : (m,) rad/s, the lowest pair's frequency for each k in ``ks`` (for k = 0 and
        k = N/2, where the modes are single, the lowest mode's).
    k : the retained nodal diameter.
    omega : (2,) rad/s, the retained pair's two frequencies.
    damping : modal damping ratio xi of the structure.
    pair : (ndof, 2) the retained pair, mass-normalised and M-orthogonal.
    angles : (n,) rad, angles of the interface points.
    radius : m, radius of the interface points at rest.
    interpolation : "points", "hermite" or "fourier" (module docstring).
    radial_op, tangential_op : (n, ndof) sparse, dof vector -> radial / tangential
        displacement at the interface points (m).
    radial_slope_op, tangential_slope_op : (n, ndof) sparse or None; d/ds at the points
        ("hermite" only).
    mass, stiffness : (ndof, ndof) sparse or None; the structure's matrices.
    stress_op : (r, ndof) sparse or None: dof vector -> the stress (Pa) at the structure's
        P stress points: r = P uniaxial rows (the beam model's outer fibres, two points per
        section, beam.structures) or r = 3 P plane-stress rows (s_xx, s_yy, s_xy point by
        point: the 2D model's boundary vertices, fem.stress); stress_angles : (P,) rad, the
        points' angles; stress_radii : (P,) m, their radii (or None).
    rotation_op : (P', ndof) sparse or None: dof vector -> the rotation (rad) of the
        material at P' points (the beam sections', the 2D model's infinitesimal rotation);
        rotation_angles : (P',) rad, their angles.
    points : (p, 2) m, undeformed coordinates of the plot points.
    cells : (c, v) int, plot cells over ``points`` (v = 2 lines, v = 3 or 6 triangles).
    pair_displacement : (p, 2, 2) m, [point, x/y, mode] displacement of the pair.
    sectors : the number of cyclic sectors of the dof numbering (dof sector by sector, each
        in its own rotated frame: the beam model's), or 0 when the numbering is not cyclic.
    families : (len(ks), f) rad/s or None: the lowest f frequencies of each k in ``ks``
        (pairs counted once), the further mode families (the 2D model).
    mode_sets : precomputed :class:`ModeSet` s by kind (the 2D model), or empty.
    info : short provenance strings (discretisation, mesh, solver).
    """

    name: str
    model: str
    ks: np.ndarray
    frequencies: np.ndarray
    k: int
    omega: np.ndarray
    damping: float
    pair: np.ndarray
    angles: np.ndarray
    radius: float
    interpolation: str
    radial_op: sp.csr_matrix
    tangential_op: sp.csr_matrix
    points: np.ndarray
    cells: np.ndarray
    pair_displacement: np.ndarray
    radial_slope_op: sp.csr_matrix | None = None
    tangential_slope_op: sp.csr_matrix | None = None
    mass: sp.csr_matrix | None = None
    stiffness: sp.csr_matrix | None = None
    stress_op: sp.csr_matrix | None = None
    stress_angles: np.ndarray | None = None
    stress_radii: np.ndarray | None = None
    rotation_op: sp.csr_matrix | None = None
    rotation_angles: np.ndarray | None = None
    sectors: int = 0
    families: np.ndarray | None = None
    mode_sets: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        def fail(what):
            raise ValueError(f"StructureModes({self.name!r}): {what}")

        if self.name not in ("disk", "casing"):
            fail("name must be 'disk' or 'casing'")
        if self.interpolation not in _INTERPOLATIONS:
            fail(f"interpolation must be one of {_INTERPOLATIONS}")
        ndof = self.pair.shape[0]
        if self.pair.ndim != 2 or self.pair.shape[1] != 2:
            fail(f"pair must be (ndof, 2), got {self.pair.shape}")
        if self.ks.shape != self.frequencies.shape or self.ks.ndim != 1:
            fail("ks and frequencies must be 1D arrays of one length")
        if self.omega.shape != (2,):
            fail("omega must have shape (2,)")
        n = self.angles.shape[0]
        for name in _OPERATORS[:4]:
            op = getattr(self, name)
            if op is None:
                if not name.endswith("slope_op") or self.interpolation == "hermite":
                    fail(f"{name} is required")
                continue
            if op.shape != (n, ndof):
                fail(f"{name} must be (n_points, ndof) = {(n, ndof)}, got {op.shape}")
        for what, rows, angles, radii in (
                ("stress", self.stress_op, self.stress_angles, self.stress_radii),
                ("rotation", self.rotation_op, self.rotation_angles, None)):
            wrong = check_recovery(rows, angles, radii, ndof, what)
            if wrong:
                fail(wrong.replace(f"{what} ", f"{what}_op ", 1))
        for name in _OPERATORS[4:6]:
            op = getattr(self, name)
            if op is not None and op.shape != (ndof, ndof):
                fail(f"{name} must be (ndof, ndof), got {op.shape}")
        if self.pair_displacement.shape != (self.points.shape[0], 2, 2):
            fail("pair_displacement must be (n_points, 2, 2)")
        arrays = [self.frequencies, self.omega, self.pair, self.angles, self.points,
                  self.pair_displacement]
        if not all(np.all(np.isfinite(a)) for a in arrays):
            fail("non-finite values")
        if self.sectors < 0 or (self.sectors and ndof % self.sectors):
            fail(f"sectors must be 0 or divide ndof = {ndof}, got {self.sectors}")
        if self.families is not None and (self.families.ndim != 2
                                          or self.families.shape[0] != self.ks.size):
            fail(f"families must be (len(ks), f), got {self.families.shape}")
        for kind, mset in self.mode_sets.items():
            if kind != mset.kind or mset.vectors.shape[0] != ndof:
                fail(f"mode set {kind!r}: kind {mset.kind!r}, {mset.vectors.shape[0]} dof "
                     f"(expected {ndof})")

    @property
    def ndof(self) -> int:
        return self.pair.shape[0]

    def frequency(self, k: int) -> float:
        """The lowest pair's frequency for nodal diameter k (rad/s)."""
        hit = np.flatnonzero(self.ks == k)
        if not hit.size:
            raise KeyError(f"{self.name}: no nodal diameter {k} in the frequency table")
        return float(self.frequencies[hit[0]])


def _pack_sparse(prefix: str, op) -> dict:
    op = sp.csr_matrix(op)
    return {f"{prefix}.data": op.data, f"{prefix}.indices": op.indices,
            f"{prefix}.indptr": op.indptr, f"{prefix}.shape": np.array(op.shape)}


def _unpack_sparse(z, prefix: str):
    if f"{prefix}.data" not in z:
        return None
    return sp.csr_matrix((z[f"{prefix}.data"], z[f"{prefix}.indices"], z[f"{prefix}.indptr"]),
                         shape=tuple(z[f"{prefix}.shape"]))


def write_modes(path: str | Path, modes: StructureModes) -> None:
    """Write atomically: a temporary file in the same folder, renamed when complete."""
    data = {"name": np.array(modes.name), "model": np.array(modes.model), "ks": modes.ks,
            "frequencies": modes.frequencies, "k": np.array(modes.k), "omega": modes.omega,
            "damping": np.array(modes.damping), "pair": modes.pair, "angles": modes.angles,
            "radius": np.array(modes.radius), "interpolation": np.array(modes.interpolation),
            "points": modes.points, "cells": modes.cells,
            "pair_displacement": modes.pair_displacement, "sectors": np.array(modes.sectors)}
    for name in _OPERATORS:
        op = getattr(modes, name)
        if op is not None:
            data.update(_pack_sparse(name, op))
    if modes.families is not None:
        data["families"] = modes.families
    data.update({name: getattr(modes, name) for name in _RECOVERY
                 if getattr(modes, name) is not None})
    for kind, mset in modes.mode_sets.items():
        data.update({f"set.{kind}.vectors": mset.vectors, f"set.{kind}.omega": mset.omega,
                     f"set.{kind}.nd": mset.nd, f"set.{kind}.top": np.array(mset.top),
                     f"set.{kind}.sectors": np.array(mset.sectors)})
    write_npz(path, data, version=FORMAT_VERSION, info=modes.info)


def read_modes(path: str | Path) -> StructureModes:
    """Read and validate a modes file; a wrong or damaged file raises ValueError."""
    with read_npz(path, version=FORMAT_VERSION, what="modes") as (z, info):
        ops = {name: _unpack_sparse(z, name) for name in _OPERATORS}
        sets = {}
        for key in z.files:
            if key.startswith("set.") and key.endswith(".vectors"):
                kind = key[4:-8]
                sets[kind] = ModeSet(kind, z[key], z[f"set.{kind}.omega"],
                                     z[f"set.{kind}.nd"], int(z[f"set.{kind}.sectors"]),
                                     float(z[f"set.{kind}.top"]))
        return StructureModes(
            name=str(z["name"]), model=str(z["model"]), ks=z["ks"],
            frequencies=z["frequencies"], k=int(z["k"]), omega=z["omega"],
            damping=float(z["damping"]), pair=z["pair"], angles=z["angles"],
            radius=float(z["radius"]), interpolation=str(z["interpolation"]),
            points=z["points"], cells=z["cells"], pair_displacement=z["pair_displacement"],
            sectors=int(z["sectors"]) if "sectors" in z else 0,
            families=z["families"] if "families" in z else None, mode_sets=sets, info=info,
            **{name: z[name] if name in z else None for name in _RECOVERY}, **ops)
