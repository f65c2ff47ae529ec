"""The modal interface (out/rom.npz): everything the contact integrator sees of the structures.

For each structure (casing, disk) a :class:`StructureInterface` holds the m retained modes of
its basis (rom.bases: m = 2 for the paper's oriented k-nodal-diameter pair, every mode for the
full-order reference), each labelled, sampled at the contact interface:

- the disk: the N blade tips, angles theta_j (rotating frame), radius R_b, the modes' radial
  and tangential tip displacements (N, m);
- the casing: n points of its contact line, equally spaced from ``angles[0]`` (fixed frame),
  radius R_c, the modes' radial and tangential displacements (n, m) and their derivatives
  d/ds along each element (m per unit of s, s in [0, 1] between points i and i + 1): a field at
  angle beta in element i is the cubic Hermite interpolant

      f(s) = H1(s) f_i + H2(s) f'_i + H3(s) f_{i+1} + H4(s) f'_{i+1},
      H1 = 1 - 3s^2 + 2s^3, H2 = s - 2s^2 + s^3, H3 = 3s^2 - 2s^3, H4 = -s^2 + s^3.

  A beam casing gives these slopes directly ("hermite"); for a smooth periodic field
  ("fourier") they are the exact derivatives of its trigonometric interpolant, so the Hermite
  rule reproduces that interpolant to O((2 pi / n)^4).
- ``flexibility``: for the pair basis, where the model gives its mass matrix, the interface
  block of M^-1, S M^-1 S^T, with S the sampling rows stacked as [radial; tangential] for the
  disk (2N rows) and [radial; radial slope; tangential; tangential slope] for the casing (4n
  rows): the paper's physical-coordinate contact correction (docs/model.md 4.2, 4.3). The richer
  bases carry none: their contact multipliers are the basis's own, exact for what is
  integrated (contact.kernel).

The :class:`ModalInterface` also holds what relates any basis to the retained pairs: ``to_pair``
(4, m), the pair coordinates [q_c1, q_c2, q_b1, q_b2] = P^T M Phi q of a state (the outputs),
``pulse`` (m,), the generalised force of a unit modal force on q_c1 (Phi_c^T M P_c1), and the
pairs' frequencies and radial pattern peaks (the pulse amplitude and the motion amplitudes
are derived from them). For the pair basis, to_pair = I and pulse = e_1.

Frames and signs: radial positive outward, tangential positive counter-clockwise. Modal
coordinates are mass-normalised: M_m = I, K_m = diag(omega^2), D_m = diag(2 xi omega).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rom.files import read_npz, write_npz
from rom.modes import check_recovery

__all__ = ["INTERFACE_FORMAT_VERSION", "ModalInterface", "StructureInterface",
           "critical_speed", "read_interface", "write_interface"]

INTERFACE_FORMAT_VERSION = 2
# tolerance of the orthonormality checks on read (mass Gram matrix of the retained modes)
_GRAM_TOL = 1e-6
_ARRAYS = ("omega", "damping", "angles", "radial", "tangential", "radial_slope",
           "tangential_slope", "flexibility", "gram", "stress", "stress_angles",
           "stress_radii", "rotation", "rotation_angles")
_COUPLING = ("to_pair", "pulse", "pair_omega", "pair_alpha")


def critical_speed(omega_c: float, omega_bd: float, k: int) -> float:
    """Omega_ct = (omega_c + omega_bd) / k (rad/s): the rotation speed at which the disk's
    counter-rotating k-nodal-diameter wave travels with the casing's forward one, from the two
    pairs' frequencies (rad/s; docs/model.md 1)."""
    return (float(omega_c) + float(omega_bd)) / k


@dataclass(frozen=True)
class StructureInterface:
    """m modes of one structure sampled at its contact interface (module docstring).

    Parameters
    ----------
    name : "disk" or "casing".
    omega : (m,) rad/s natural frequencies.
    damping : (m,) modal damping ratios xi.
    angles : (n,) rad, interface points (disk: blade tips, rotating frame; casing: equally
        spaced points of the contact line, fixed frame).
    radius : m, radius of the interface points at rest.
    radial, tangential : (n, m) m per unit modal coordinate.
    radial_slope, tangential_slope : (n, m) d/ds per element (casing), None for the disk.
    flexibility : (p, p) interface block of M^-1 (1/kg), p = 2n (disk) or 4n (casing); None
        when the model does not give its mass matrix.
    gram : (m, m) P^T M P of the retained modes, where the mass is known (else None).
    labels : (m,) what each mode is (rom.bases.Basis.labels).
    stress : (r, m) Pa per unit modal coordinate, the stress at the structure's P stress
        points (rom.StructureModes.stress_op): r = P uniaxial rows (the beam model's outer
        fibres at the blade roots and the ring nodes) or 3 P plane-stress rows (s_xx, s_yy,
        s_xy point by point, the 2D model's boundary vertices), else None; stress_angles :
        (P,) rad, the points' angles (disk: rotating frame; casing: fixed frame);
        stress_radii : (P,) m, their radii, or None.
    rotation : (P', m) rad per unit modal coordinate, the rotation of the material at P'
        points, else None; rotation_angles : (P',) rad, their angles.
    """

    name: str
    omega: np.ndarray
    damping: np.ndarray
    angles: np.ndarray
    radius: float
    radial: np.ndarray
    tangential: np.ndarray
    radial_slope: np.ndarray | None = None
    tangential_slope: np.ndarray | None = None
    flexibility: np.ndarray | None = None
    gram: np.ndarray | None = None
    labels: tuple = ()
    stress: np.ndarray | None = None
    stress_angles: np.ndarray | None = None
    stress_radii: np.ndarray | None = None
    rotation: np.ndarray | None = None
    rotation_angles: np.ndarray | None = None

    def __post_init__(self):
        def fail(what):
            raise ValueError(f"StructureInterface({self.name!r}): {what}")

        if self.name not in ("disk", "casing"):
            fail("name must be 'disk' or 'casing'")
        m = self.omega.shape[0] if self.omega.ndim == 1 else -1
        if m < 1:
            fail(f"omega must be a non-empty 1D array, got shape {self.omega.shape}")
        if self.damping.shape != (m,):
            fail(f"damping must be ({m},), got {self.damping.shape}")
        if self.labels and len(self.labels) != m:
            fail(f"{len(self.labels)} labels for {m} modes")
        if self.angles.ndim != 1 or self.angles.size < 1:
            fail("angles must be a non-empty 1D array")
        n = self.angles.size
        for name in ("radial", "tangential"):
            if getattr(self, name).shape != (n, m):
                fail(f"{name} must be (n_points, n_modes) = {(n, m)}, "
                     f"got {getattr(self, name).shape}")
        slopes = (self.radial_slope, self.tangential_slope)
        if self.name == "casing":
            for name, arr in zip(("radial_slope", "tangential_slope"), slopes, strict=True):
                if arr is None or arr.shape != (n, m):
                    fail(f"{name} must be (n_points, n_modes) = {(n, m)}")
            if n < 3:
                fail("the casing needs at least 3 interface points")
            spacing = np.diff(self.angles)
            if not np.allclose(spacing, 2 * np.pi / n, rtol=1e-9, atol=1e-12):
                fail("casing interface points must be equally spaced over 2 pi, increasing")
        elif any(a is not None for a in slopes):
            fail("the disk's interface has no slopes")
        p = (4 if self.name == "casing" else 2) * n
        if self.flexibility is not None:
            if self.flexibility.shape != (p, p):
                fail(f"flexibility must be {(p, p)}, got {self.flexibility.shape}")
            if not np.allclose(self.flexibility, self.flexibility.T,
                               rtol=1e-8, atol=1e-12 * np.abs(self.flexibility).max()):
                fail("flexibility (an inverse mass block) must be symmetric")
        if self.gram is not None:
            if self.gram.shape != (m, m):
                fail(f"gram must be {(m, m)}, got {self.gram.shape}")
            err = np.abs(self.gram - np.eye(m)).max()
            if err > _GRAM_TOL:
                fail(f"modes are not mass-orthonormal: |P^T M P - I| = {err:.2e} "
                     f"> {_GRAM_TOL:g}")
        for what, rows, angles, radii in (
                ("stress", self.stress, self.stress_angles, self.stress_radii),
                ("rotation", self.rotation, self.rotation_angles, None)):
            wrong = check_recovery(rows, angles, radii, m, what)
            if wrong:
                fail(wrong)
        if not (self.radius > 0 and np.isfinite(self.radius)):
            fail("radius must be positive")
        if np.any(self.omega < 0) or np.any(self.damping < 0):
            fail("omega and damping must be non-negative")
        for name in _ARRAYS:
            arr = getattr(self, name)
            if arr is not None and not np.all(np.isfinite(arr)):
                fail(f"non-finite values in {name}")

    @property
    def n_modes(self) -> int:
        return self.omega.size

    @property
    def n_points(self) -> int:
        return self.angles.size

    @property
    def stress_components(self) -> int:
        """Rows per stress point: 1 (uniaxial: the beam's fibres), 3 (plane stress), 0 (no
        stress rows)."""
        return 0 if self.stress is None else self.stress.shape[0] // self.stress_angles.size

    def sampling(self) -> np.ndarray:
        """(p, m): the stacked interface rows, in the order of ``flexibility``."""
        rows = [self.radial, self.tangential] if self.name == "disk" else \
            [self.radial, self.radial_slope, self.tangential, self.tangential_slope]
        return np.vstack(rows)

    def residual_flexibility_min(self) -> float | None:
        """Smallest eigenvalue of flexibility - S S^T, relative to the largest of flexibility.

        M^-1 = sum over all modes of phi phi^T, so the retained modes' part S S^T can never
        exceed it: a clearly negative value means an inconsistent file.
        """
        if self.flexibility is None:
            return None
        s = self.sampling()
        resid = self.flexibility - s @ s.T
        top = np.abs(np.linalg.eigvalsh(self.flexibility)).max()
        return float(np.linalg.eigvalsh(resid).min() / top) if top > 0 else 0.0


@dataclass(frozen=True)
class ModalInterface:
    """The modal interface of one case: both structures, their relation to the pairs, and
    provenance.

    Parameters
    ----------
    casing, disk : the two structures' interfaces.
    k : the nodal diameter of the retained pairs.
    model : "beam", "beam-full" or "fem".
    basis : the basis kind ("pair", "cutoff", "family", "craig-bampton").
    to_pair : (4, m) state -> pair coordinates (identity for the pair basis).
    pulse : (m,) generalised force of a unit modal force on q_c1.
    pair_omega : (2,) rad/s, the casing's and the disk's pair frequency.
    pair_alpha : (2,) m, the casing's and the disk's radial pattern peak per unit pair
        coordinate.
    info : provenance (source hashes, discretisation, orientation checks), strings.
    """

    casing: StructureInterface
    disk: StructureInterface
    k: int
    model: str
    basis: str
    to_pair: np.ndarray
    pulse: np.ndarray
    pair_omega: np.ndarray
    pair_alpha: np.ndarray
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        def fail(what):
            raise ValueError(f"ModalInterface: {what}")

        if self.casing.name != "casing" or self.disk.name != "disk":
            fail("casing and disk interfaces swapped or misnamed")
        if self.k < 1:
            fail(f"k must be >= 1, got {self.k}")
        m = self.n_modes
        if self.to_pair.shape != (4, m) or self.pulse.shape != (m,):
            fail(f"to_pair must be (4, {m}) and pulse ({m},), got {self.to_pair.shape} and "
                 f"{self.pulse.shape}")
        if self.pair_omega.shape != (2,) or self.pair_alpha.shape != (2,):
            fail("pair_omega and pair_alpha must be (2,)")
        if not (np.all(self.pair_omega > 0) and np.all(self.pair_alpha > 0)):
            fail("pair_omega and pair_alpha must be positive")
        for name in ("to_pair", "pulse", "pair_omega", "pair_alpha"):
            if not np.all(np.isfinite(getattr(self, name))):
                fail(f"non-finite values in {name}")

    @property
    def n_modes(self) -> int:
        return self.casing.n_modes + self.disk.n_modes

    @property
    def n_blades(self) -> int:
        return self.disk.n_points

    @property
    def omega_max(self) -> float:
        return float(max(self.casing.omega.max(), self.disk.omega.max()))

    @property
    def critical_speed(self) -> float:
        """rad/s, Omega_ct of the retained pairs (:func:`critical_speed`)."""
        return critical_speed(self.pair_omega[0], self.pair_omega[1], self.k)


def _pack(prefix: str, s: StructureInterface) -> dict:
    data = {f"{prefix}.name": np.array(s.name), f"{prefix}.radius": np.array(s.radius),
            f"{prefix}.labels": np.array(s.labels, dtype=str)}
    for name in _ARRAYS:
        arr = getattr(s, name)
        if arr is not None:
            data[f"{prefix}.{name}"] = np.asarray(arr, dtype=float)
    return data


def _unpack(z, prefix: str) -> StructureInterface:
    arrays = {name: (z[f"{prefix}.{name}"] if f"{prefix}.{name}" in z else None)
              for name in _ARRAYS}
    return StructureInterface(name=str(z[f"{prefix}.name"]),
                              radius=float(z[f"{prefix}.radius"]),
                              labels=tuple(z[f"{prefix}.labels"].tolist()), **arrays)


def write_interface(path: str | Path, interface: ModalInterface) -> None:
    """Write out/rom.npz atomically (a temporary file renamed when complete)."""
    data = {"k": np.array(interface.k), "model": np.array(interface.model),
            "basis": np.array(interface.basis),
            **{name: np.asarray(getattr(interface, name), dtype=float) for name in _COUPLING},
            **_pack("casing", interface.casing), **_pack("disk", interface.disk)}
    write_npz(path, data, version=INTERFACE_FORMAT_VERSION, info=interface.info)


def read_interface(path: str | Path) -> ModalInterface:
    """Read and validate a modal interface file; a wrong or damaged file raises ValueError."""
    with read_npz(path, version=INTERFACE_FORMAT_VERSION, what="modal interface") as (z, info):
        return ModalInterface(casing=_unpack(z, "casing"), disk=_unpack(z, "disk"),
                              k=int(z["k"]), model=str(z["model"]), basis=str(z["basis"]),
                              info=info, **{name: z[name] for name in _COUPLING})
