"""Synthetic structures for the rom and contact tests (no beam or FEM model needed).

- the casing: an inextensional thin ring, mean radius R, whose k-ND pair is, per unit
  amplitude, radial v = cos(k theta), tangential u = -sin(k theta)/k (u' + v = 0, no
  stretching) and the pair turned by pi/(2k); frequency from the thin-ring formula
  (docs/model.md 2); sampled at n equally spaced nodes with Hermite slopes d/ds = (2 pi/n) d/dtheta.
- the disk: N blade tips whose pair's radial pattern is cos/sin(k theta_j), tangential pattern
  ``lean`` times the radial one (a curved blade couples them).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from rom import ModalInterface, StructureInterface, StructureModes

E_C, RHO_C, H_C, W_C, R_C = 70e9, 2800.0, 0.01, 0.1, 0.4895  # Table 1 (docs/model.md 2)
R_B = 0.4795


def ring_frequency(k: int) -> float:
    """Thin-ring in-plane inextensional frequency (docs/model.md 2), rad/s."""
    inertia, area = W_C * H_C**3 / 12, W_C * H_C
    return np.sqrt(E_C * inertia / (RHO_C * area * R_C**4)) * k * (k * k - 1) / np.sqrt(k * k + 1)


def _ring_fields(k, angles, phase):
    v = np.cos(k * angles - phase)
    u = -np.sin(k * angles - phase) / k
    dv = -k * np.sin(k * angles - phase)
    du = -np.cos(k * angles - phase)
    return v, dv, u, du


def casing_modes(*, k=4, n=40, turn=0.3, omega_high=None, sign=1.0,
                 alpha=0.47) -> StructureModes:
    """StructureModes of the synthetic ring: dof vector [v (n), v_s (n), u (n), u_s (n)].

    ``alpha`` is the radial amplitude per unit modal coordinate (m / sqrt(kg)): 0.47 is
    1 / sqrt(rho A R pi (1 + 1/k^2)) for Table 1's ring and k = 4.
    The pair is stored turned by ``turn`` rad in its plane (and mode 2 times ``sign``), so
    orienting it is a real task. The mass is diagonal, scaled to make the pair orthonormal;
    the stiffness has the pair as eigenvectors at omega_k and ``omega_high`` elsewhere.
    """
    angles = 2 * np.pi * np.arange(n) / n
    ds = 2 * np.pi / n
    cols = []
    for phase in (0.0, np.pi / 2):
        v, dv, u, du = _ring_fields(k, angles, phase)
        cols.append(np.concatenate([v, dv * ds, u, du * ds]))
    pair = alpha * np.stack(cols, axis=1)
    c, s = np.cos(turn), np.sin(turn)
    pair = pair @ np.array([[c, -s * sign], [s, c * sign]])
    ndof = 4 * n
    weights = np.full(ndof, 1.0)
    mass_scale = 1.0 / (pair[:, 0] @ pair[:, 0])  # pair^T M pair = I for M = scale * I
    mass = sp.diags(weights * mass_scale).tocsr()
    omega = ring_frequency(k)
    high = 20 * omega if omega_high is None else omega_high
    mp = mass @ pair
    stiff = high**2 * mass.toarray() + (omega**2 - high**2) * mp @ mp.T
    eye = sp.identity(n, format="csr")
    zero = sp.csr_matrix((n, n))
    rad = sp.hstack([eye, zero, zero, zero]).tocsr()
    rad_s = sp.hstack([zero, eye, zero, zero]).tocsr()
    tan = sp.hstack([zero, zero, eye, zero]).tocsr()
    tan_s = sp.hstack([zero, zero, zero, eye]).tocsr()
    ks = np.arange(2, 8)
    return StructureModes(
        name="casing", model="beam", ks=ks, frequencies=np.array([ring_frequency(kk)
                                                                 for kk in ks]),
        k=k, omega=np.array([omega, omega]), damping=0.03, pair=pair, angles=angles,
        radius=R_C, interpolation="hermite", radial_op=rad, tangential_op=tan,
        radial_slope_op=rad_s, tangential_slope_op=tan_s, mass=mass,
        stiffness=sp.csr_matrix(stiff), points=np.zeros((1, 2)), cells=np.zeros((0, 2), int),
        pair_displacement=np.zeros((1, 2, 2)), info={"synthetic": "thin ring"})


def disk_modes(*, n_blades=22, k=4, lean=0.5, omega=500.0, turn=-0.7, extra=2,
               omega_high=None, alpha=0.25) -> StructureModes:
    """StructureModes of the synthetic disk: per blade dof (radial, tangential) at the tip
    plus ``extra`` internal dof; the pair lives on the tips only; ``alpha`` is its radial
    tip amplitude per unit modal coordinate (m / sqrt(kg))."""
    theta = 2 * np.pi * np.arange(n_blades) / n_blades
    ndof = (2 + extra) * n_blades
    cols = []
    for f in (np.cos(k * theta), np.sin(k * theta)):
        x = np.zeros(ndof)
        x[0:n_blades] = f
        x[n_blades:2 * n_blades] = lean * f
        cols.append(x)
    pair = alpha * np.stack(cols, axis=1)
    c, s = np.cos(turn), np.sin(turn)
    pair = pair @ np.array([[c, -s], [s, c]])
    scale = 1.0 / (pair[:, 0] @ pair[:, 0])
    mass = sp.diags(np.full(ndof, scale)).tocsr()
    high = 20 * omega if omega_high is None else omega_high
    mp = mass @ pair
    stiff = high**2 * mass.toarray() + (omega**2 - high**2) * mp @ mp.T
    rows = np.arange(n_blades)
    rad = sp.csr_matrix((np.ones(n_blades), (rows, rows)), shape=(n_blades, ndof))
    tan = sp.csr_matrix((np.ones(n_blades), (rows, rows + n_blades)), shape=(n_blades, ndof))
    ks = np.arange(1, n_blades // 2)
    return StructureModes(
        name="disk", model="beam", ks=ks, frequencies=np.full(ks.size, omega), k=k,
        omega=np.array([omega, omega]), damping=0.005, pair=pair, angles=theta, radius=R_B,
        interpolation="points", radial_op=rad, tangential_op=tan, mass=mass,
        stiffness=sp.csr_matrix(stiff), points=np.zeros((1, 2)), cells=np.zeros((0, 2), int),
        pair_displacement=np.zeros((1, 2, 2)), info={"synthetic": "tip pattern"})


def rigid_casing(n=16) -> StructureInterface:
    """A casing that does not move at the interface (zero patterns, flexibility 0)."""
    angles = 2 * np.pi * np.arange(n) / n
    z = np.zeros((n, 2))
    return StructureInterface(name="casing", omega=np.array([100.0, 100.0]),
                              damping=np.array([0.0, 0.0]), angles=angles, radius=R_C,
                              radial=z, tangential=z, radial_slope=z, tangential_slope=z,
                              flexibility=np.zeros((4 * n, 4 * n)))


def one_blade(*, omega=(300.0, 700.0), xi=0.01, tip=((0.3, 0.1), (-0.08, 0.25)),
              theta=0.0) -> StructureInterface:
    """A single blade with two modes: tip[i] = (radial, tangential) of mode i (m per unit q).

    The two modes are the whole model (flexibility = S S^T), so the ROM is exact.
    """
    tip = np.asarray(tip, dtype=float)
    radial, tangential = tip[:, 0][None, :], tip[:, 1][None, :]
    s = np.vstack([radial, tangential])
    return StructureInterface(name="disk", omega=np.array(omega, float),
                              damping=np.full(2, xi), angles=np.array([theta]), radius=R_B,
                              radial=radial, tangential=tangential, flexibility=s @ s.T)


def interface(casing: StructureInterface, disk: StructureInterface, k=4) -> ModalInterface:
    """A two-modes-per-structure interface; the pair's radial peaks (1 for a rigid casing,
    whose patterns vanish: only the pulse amplitude derivation would use it)."""
    m = casing.n_modes + disk.n_modes
    peaks = [float(np.abs(s.radial).max()) or 1.0 for s in (casing, disk)]
    return ModalInterface(casing=casing, disk=disk, k=k, model="beam", basis="pair",
                          to_pair=np.eye(4, m), pulse=np.eye(m)[0],
                          pair_omega=np.array([casing.omega[0], disk.omega[0]]),
                          pair_alpha=np.array(peaks), info={})
