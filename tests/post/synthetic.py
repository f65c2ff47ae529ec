"""Small synthetic results for the post tests: a ring casing and a bladed disk of radial lines
carrying cos/sin(k theta) pairs, one time history and a sweep (no solver involved)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.sparse as sp

from contact import SimulationResult, SweepResult, simulation_filename
from rom import StructureModes

R_C, R_B = 0.4895, 0.4795  # Table 1 radii (docs/model.md 2)
BLADE = 0.15  # blade length of the synthetic disk: any value in (0, R_B) draws
K, N = 4, 22
OMEGA_C, OMEGA_BD = 876.6, 498.0  # thin-ring k = 4 and the disk value it implies (docs/model.md 2)


def _polar_to_xy(theta, ur, ut):
    return np.stack([ur * np.cos(theta) - ut * np.sin(theta),
                     ur * np.sin(theta) + ut * np.cos(theta)], axis=-1)


def _modes(name, points, cells, theta, pair_xy, omega, ks, freqs, iface_angles, radius):
    p = len(points)
    ndof = 2 * p
    n = len(iface_angles)
    zero = sp.csr_matrix((n, ndof))
    return StructureModes(
        name=name, model="beam", ks=np.asarray(ks), frequencies=np.asarray(freqs, float), k=K,
        omega=np.array([omega, omega]), damping=0.01,
        pair=pair_xy.transpose(0, 1, 2).reshape(ndof, 2), angles=iface_angles, radius=radius,
        interpolation="fourier" if name == "casing" else "points", radial_op=zero,
        tangential_op=zero, points=points, cells=cells, pair_displacement=pair_xy,
        info={"source": "synthetic"})


def make_casing(n=96, k=K, phase=0.0):
    """Ring of n points, line cells; inextensional pair u_r = cos/sin(k (theta - phase))."""
    theta = 2 * np.pi * np.arange(n) / n
    points = R_C * np.column_stack([np.cos(theta), np.sin(theta)])
    cells = np.column_stack([np.arange(n), (np.arange(n) + 1) % n])
    # inextensional ring: u_r = -d u_t / d theta
    a = k * (theta - phase)
    m1 = _polar_to_xy(theta, np.cos(a), -np.sin(a) / k)
    m2 = _polar_to_xy(theta, np.sin(a), np.cos(a) / k)
    pair = 1e-3 * np.stack([m1, m2], axis=-1)
    ks = np.arange(2, 9)
    # thin-ring law k (k^2 - 1) / sqrt(k^2 + 1) (docs/model.md 2), scaled to OMEGA_C at k = 4
    shape = ks * (ks**2 - 1) / np.sqrt(ks**2 + 1)
    freqs = OMEGA_C * shape / shape[ks == K]
    return _modes("casing", points, cells, theta, pair, OMEGA_C, ks, freqs, theta, R_C)


def make_disk(n_blades=N, nodes=10, k=K):
    """N radial blades of ``nodes`` points each, line cells; tip pattern cos/sin(k theta_j)."""
    tj = 2 * np.pi * np.arange(n_blades) / n_blades
    xi = np.linspace(0, 1, nodes)
    r = R_B - BLADE + BLADE * xi
    theta = np.repeat(tj, nodes)
    rr = np.tile(r, n_blades)
    points = np.column_stack([rr * np.cos(theta), rr * np.sin(theta)])
    start = np.arange(n_blades)[:, None] * nodes
    seg = start + np.arange(nodes - 1)[None, :]
    cells = np.column_stack([seg.ravel(), seg.ravel() + 1])
    bend = np.tile(xi**2, n_blades)
    m1 = _polar_to_xy(theta, 0.3 * bend * np.cos(k * theta), bend * np.cos(k * theta))
    m2 = _polar_to_xy(theta, 0.3 * bend * np.sin(k * theta), bend * np.sin(k * theta))
    pair = 1e-3 * np.stack([m1, m2], axis=-1)
    ks = np.arange(1, n_blades // 2)
    freqs = OMEGA_BD * (1.2 - 0.8 / ks)  # a rising, saturating disk curve, OMEGA_BD at k = 4
    return _modes("disk", points, cells, theta, pair, OMEGA_BD, ks, freqs, tj, R_B)


def make_history(omega=330.0, n=1200, n_blades=N, motion="sustained"):
    t = np.linspace(0.0, 0.12, n)
    w = np.array([OMEGA_C, OMEGA_C, OMEGA_BD, OMEGA_BD])
    phase = np.array([0.0, np.pi / 2, 0.3, 0.3 + np.pi / 2])
    env = 1e-3 * (1 + 0.5 * np.sin(7 * t))[:, None] * np.array([1.0, 1.0, 0.4, 0.4])
    q = env * np.cos(w[None, :] * t[:, None] + phase[None, :])
    tj = 2 * np.pi * np.arange(n_blades) / n_blades
    beta = omega * t[:, None] + tj[None, :]
    wave = np.cos(K * beta - OMEGA_C * t[:, None]) ** 2
    gap = 0.01 - 0.012 * (1 + 0.5 * np.sin(7 * t))[:, None] * wave
    force = 5e4 * np.maximum(0.0, -gap)
    gap = np.maximum(gap, 0.0)
    return SimulationResult(omega=omega, time=t, q=q, gap=gap, normal_force=force,
                            blade_angles=tj, friction=0.1, step=1e-6, method="lagrange",
                            model="beam", motion=motion, status="completed")


def make_sweep(directory="."):
    omega = np.linspace(300.0, 400.0, 11)
    ct = (OMEGA_C + OMEGA_BD) / K
    motion = tuple("divergent" if abs(o - ct) < 8 else "sustained" if abs(o - ct) < 25
                   else "damped" for o in omega)
    amp_c = np.where(np.array(motion) == "divergent", 0.05,
                     np.where(np.array(motion) == "sustained", 2e-3, 2e-4))
    return SweepResult(directory=Path(directory), omega=omega, motion=motion,
                       max_amplitude_casing=amp_c, max_amplitude_disk=0.7 * amp_c,
                       contact_fraction=np.where(amp_c > 1e-3, 0.3, 0.01),
                       growth_rate=np.where(amp_c > 1e-2, 5.0, -3.0),
                       files=tuple(simulation_filename(i) for i in range(len(omega))),
                       critical_speed_numerical=float(omega[np.array(motion) != "damped"][0]),
                       tail_amplitude=np.where(amp_c > 1e-3, 0.5 * amp_c, 0.0),
                       confidence=("high",) * len(omega), reason=("",) * len(omega))


def write_case(root: Path, *, sweep: bool = True) -> Path:
    """A case directory with the paper's case.toml, synthetic modes files and, when ``sweep``,
    a synthetic out/sim/ (one run per speed); returns the case directory."""
    from contact import write_simulation, write_sweep
    from rom import write_modes

    src = Path(__file__).resolve().parents[2] / "cases" / "paper-n22-k4" / "case.toml"
    case_dir = root / "paper-n22-k4"
    (case_dir / "out" / "modes").mkdir(parents=True)
    (case_dir / "case.toml").write_text(src.read_text())
    write_modes(case_dir / "out" / "modes" / "disk.npz", make_disk())
    write_modes(case_dir / "out" / "modes" / "casing.npz", make_casing())
    if sweep:
        sim = case_dir / "out" / "sim"
        table = make_sweep(sim)
        for i, (w, m) in enumerate(zip(table.omega, table.motion, strict=True)):
            write_simulation(sim / table.files[i], make_history(omega=float(w), motion=m))
        write_sweep(sim / "sweep.npz", table)
    return case_dir
