"""One run at one rotation speed (:class:`SimulationResult`) and the format of the results
files: ``out/sim/speed-NNN.npz`` (:func:`write_simulation`, :func:`read_simulation`) and the
zip container and format version that ``sweep.npz`` (contact.results) shares.

Arrays (SI units; n output times, N blades):

- ``time`` (n,) s; ``q`` (n, 4) the modal coordinates [q_c1, q_c2, q_b1, q_b2] (mass-
  normalised, sqrt(kg) m); the casing's in the fixed frame, the disk's in the rotating frame;
- ``gap`` (n, N) m: blade j's radial gap g_j (docs/model.md 4.1) after the contact correction;
- ``normal_force`` (n, N) N: the contact force lambda_j >= 0, averaged over the output
  interval (each output sample is the impulse over the interval divided by its length);
  ``tangential_force`` = friction * normal_force (pure sliding; it drags the casing forward
  and brakes the blade).

Motions: "damped", "sustained", "divergent", "permanent_contact" (docs/contact.md);
status: "completed", "diverged" (stopped at the divergence threshold), "nonfinite" (stopped
when the state stopped being finite; the outputs up to there are kept).

Stored precision (format version 3): ``time`` exact (float64); ``q``, ``gap`` and
``normal_force`` to float32 precision (float64, exact, for an array with a value beyond
float32's range); the readers return float64 arrays. The classification ran on the run's
float64 outputs before they were written: its verdict and numbers (``stats``, sweep.npz) are
stored as computed.

File layout (version 3): a zip of ``.npy`` members, each compressed with bzip2, as
``numpy.load`` reads them. Scalars, strings and ``normal_force`` (mostly zeros) are plain
arrays; ``time``, ``q`` and ``gap`` are stored losslessly (to their stored dtype) as byte
planes of the time differences of their bit patterns (``encoding``, a JSON string, gives
each one's dtype, shape and difference order; :func:`read_simulation` decodes them): smooth
histories whose low mantissa bits are noise compress to a third of their size that way, where
compression alone gains little. Version 2 (uncompressed; ``q`` in float64) is still read.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rom.files import DamagedFileError, atomic_path, read_npz

__all__ = ["MOTIONS", "READABLE_VERSIONS", "RESULT_FORMAT_VERSION", "STATUSES",
           "SimulationResult", "read_simulation", "readable_version", "write_simulation",
           "write_zip"]

RESULT_FORMAT_VERSION = 3
READABLE_VERSIONS = (2, 3)  # version 2: uncompressed, q in float64, histories as plain arrays
MOTIONS = ("damped", "sustained", "divergent", "permanent_contact")
STATUSES = ("completed", "diverged", "nonfinite")


@dataclass(frozen=True)
class SimulationResult:
    """One run at one rotation speed.

    Parameters
    ----------
    omega : rad/s rotation speed.
    time : (n,) s output times.
    q : (n, 4) modal coordinates [q_c1, q_c2, q_b1, q_b2].
    gap : (n, N) m blade gaps after correction.
    normal_force : (n, N) N contact forces, averaged over the output interval.
    blade_angles : (N,) rad tip angles theta_j (rotating frame).
    friction : Coulomb coefficient mu.
    step : s time step of the integration.
    method : "lagrange", "lcp" or "penalty".
    model : "beam", "beam-full" or "fem".
    motion : one of MOTIONS.
    status : one of STATUSES.
    stats : numbers of the run (steps, contact_steps, contact_fraction, max_penetration,
        max_amplitude_casing, max_amplitude_disk, growth_rate, ...), floats; and the tail's
        energy by structure and nodal diameter (tail_energy_nd, J, [casing, disk] lists by
        diameter) with its leading groups in words (energy_pattern, family_pattern;
        contact.energy).
    block_time : (B,) s, block_energy : (B, 2, D + 1) J: the mean modal energy of the casing
        and the disk by nodal diameter 0 .. D over blocks of a revolution starting at
        block_time (contact.energy); None in files written before they were kept.
    casing_point : (n,) m, the radial displacement of the casing's first interface point at
        casing_point_angle (rad, fixed frame) at each output; None in files written before.
    """

    omega: float
    time: np.ndarray
    q: np.ndarray
    gap: np.ndarray
    normal_force: np.ndarray
    blade_angles: np.ndarray
    friction: float
    step: float
    method: str
    model: str
    motion: str
    status: str
    stats: dict = field(default_factory=dict)
    block_time: np.ndarray | None = None
    block_energy: np.ndarray | None = None
    casing_point: np.ndarray | None = None
    casing_point_angle: float = 0.0

    def __post_init__(self):
        n, nb = self.time.shape[0], self.blade_angles.shape[0]
        if self.casing_point is not None and self.casing_point.shape != (n,):
            raise ValueError(f"SimulationResult: casing_point must be ({n},)")
        if (self.block_time is None) != (self.block_energy is None) or (
                self.block_time is not None and (
                    self.block_energy.ndim != 3 or self.block_energy.shape[:2] !=
                    (self.block_time.shape[0], 2))):
            raise ValueError("SimulationResult: block_time (B,) and block_energy (B, 2, D + 1) "
                             "go together")
        if self.time.ndim != 1 or self.q.shape != (n, 4):
            raise ValueError(f"SimulationResult: time must be (n,) and q (n, 4), got "
                             f"{self.time.shape} and {self.q.shape}")
        for name in ("gap", "normal_force"):
            if getattr(self, name).shape != (n, nb):
                raise ValueError(f"SimulationResult: {name} must be {(n, nb)}, got "
                                 f"{getattr(self, name).shape}")
        if self.motion not in MOTIONS or self.status not in STATUSES:
            raise ValueError(f"SimulationResult: motion {self.motion!r} or status "
                             f"{self.status!r} unknown")
        for name in ("time", "q", "gap", "normal_force"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"SimulationResult: non-finite values in {name}")

    @property
    def tangential_force(self) -> np.ndarray:
        """(n, N) N friction force magnitude, mu times the normal force."""
        return self.friction * self.normal_force

    @property
    def n_blades(self) -> int:
        return self.blade_angles.shape[0]


def _compact(values: np.ndarray) -> np.ndarray:
    """float32, or float64 where float32 would overflow (a value beyond 3.4e38 is kept)."""
    if values.size and np.abs(values).max() > np.finfo(np.float32).max:
        return values.astype(np.float64)
    return values.astype(np.float32)


# the difference order along time of each encoded history: the output times are evenly
# spaced (first differences nearly constant), the coordinates and gaps smooth (second)
_DELTA = {"time": 1, "q": 2, "gap": 2}


def _encode(values: np.ndarray, order: int) -> tuple[np.ndarray, dict]:
    """(uint8 planes (w, m, n), spec): a float array (n, ...) stored losslessly as the byte
    planes of the order-th time differences (wrapping integers) of its m columns' bit
    patterns, each plane a byte of every sample (the high bytes of differences are mostly
    zero: they compress to nothing)."""
    a = np.asarray(values)
    n, w = a.shape[0], a.dtype.itemsize
    m = int(np.prod(a.shape[1:], dtype=int))
    ints = np.dtype(f"<i{w}")
    cols = np.ascontiguousarray(a.reshape(n, m).T, dtype=np.dtype(f"<f{w}")).view(ints)
    for _ in range(order if n > 1 else 0):
        cols = np.concatenate([cols[:, :1], np.diff(cols, axis=1)], axis=1)
    planes = np.ascontiguousarray(np.moveaxis(cols.view(np.uint8).reshape(m, n, w), -1, 0))
    return planes, {"dtype": f"<f{w}", "shape": list(a.shape), "delta": order}


def _decode(planes: np.ndarray, spec: dict, name: str) -> np.ndarray:
    """The float64 array :func:`_encode` stored (ValueError for a malformed one)."""
    try:
        kind, shape, order = np.dtype(spec["dtype"]), tuple(spec["shape"]), int(spec["delta"])
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(f"{name}: malformed encoding {spec!r} ({err})") from None
    w = kind.itemsize
    n = shape[0] if shape else -1
    m = int(np.prod(shape[1:], dtype=int)) if shape else -1
    if kind.kind != "f" or w not in (4, 8) or not 0 <= order <= 3 or \
            planes.dtype != np.uint8 or planes.shape != (w, m, n):
        raise ValueError(f"{name}: stored planes {planes.dtype}{list(planes.shape)} do not "
                         f"match the encoding {spec!r}")
    ints = np.dtype(f"<i{w}")
    cols = np.ascontiguousarray(np.moveaxis(planes, 0, -1)).view(ints).reshape(m, n)
    for _ in range(order if n > 1 else 0):
        cols = np.cumsum(cols, axis=1, dtype=ints)  # wraps as the differences did
    return np.ascontiguousarray(cols.view(kind).T).reshape(shape).astype(np.float64)


def write_zip(path: str | Path, arrays: dict, *, version: int) -> None:
    """Write ``arrays`` atomically as an npz whose members are bzip2-compressed, with the
    ``format_version`` and the (empty) provenance strings ``rom.files.read_npz`` reads."""
    data = {"format_version": np.array(version), **arrays,
            "info_keys": np.array([], dtype=str), "info_values": np.array([], dtype=str)}
    with atomic_path(path) as tmp, \
            zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_BZIP2, compresslevel=9) as zf:
        for name, value in data.items():
            with zf.open(f"{name}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(value), allow_pickle=False)


def readable_version(path: Path, what: str) -> int:
    """The format version of a results file, refused unless readable (DamagedFileError naming
    the file and the version); a file that cannot be opened is left to ``read_npz``."""
    try:
        with np.load(path, allow_pickle=False) as z:
            found = int(z["format_version"])
    except Exception:  # read_npz names the problem
        return RESULT_FORMAT_VERSION
    if found not in READABLE_VERSIONS:
        raise DamagedFileError(f"{path}: {what} file of format_version {found}; this modalrub "
                               f"reads versions {' and '.join(map(str, READABLE_VERSIONS))} "
                               "(rerun the simulate stage to rewrite it)")
    return found


def write_simulation(path: str | Path, r: SimulationResult) -> None:
    """Write one run atomically (format version 3: module docstring)."""
    histories = {"time": np.asarray(r.time, dtype=np.float64), "q": _compact(r.q),
                 "gap": _compact(r.gap)}
    encoded = {name: _encode(values, _DELTA[name]) for name, values in histories.items()}
    data = {"omega": np.array(r.omega), **{name: e[0] for name, e in encoded.items()},
            "encoding": np.array(json.dumps({name: e[1] for name, e in encoded.items()})),
            "normal_force": _compact(r.normal_force),
            "blade_angles": r.blade_angles, "friction": np.array(r.friction),
            "step": np.array(r.step), "method": np.array(r.method),
            "model": np.array(r.model), "motion": np.array(r.motion),
            "status": np.array(r.status), "stats": np.array(json.dumps(r.stats))}
    if r.casing_point is not None:
        data.update(casing_point=_compact(np.asarray(r.casing_point, dtype=float)),
                    casing_point_angle=np.array(r.casing_point_angle))
    if r.block_time is not None:
        data.update(block_time=np.asarray(r.block_time, dtype=np.float64),
                    block_energy=_compact(np.asarray(r.block_energy, dtype=float)))
    write_zip(path, data, version=RESULT_FORMAT_VERSION)


def read_simulation(path: str | Path) -> SimulationResult:
    """Read one run (format version 3, or 2); a wrong or damaged file raises
    rom.files.DamagedFileError naming it."""
    version = readable_version(Path(path), "simulation")
    with read_npz(path, version=version, what="simulation") as (z, _):
        if version == 2:
            time, q, gap = z["time"], z["q"].astype(float), z["gap"].astype(float)
        else:
            try:
                encoding = json.loads(str(z["encoding"]))
            except json.JSONDecodeError as err:
                raise ValueError(f"malformed encoding ({err})") from None
            if not isinstance(encoding, dict):
                raise ValueError("malformed encoding (not a JSON object)")
            time, q, gap = (_decode(z[n], encoding.get(n), n) for n in ("time", "q", "gap"))
        return SimulationResult(
            omega=float(z["omega"]), time=time, q=q, gap=gap,
            normal_force=z["normal_force"].astype(float),
            blade_angles=z["blade_angles"], friction=float(z["friction"]),
            step=float(z["step"]), method=str(z["method"]), model=str(z["model"]),
            motion=str(z["motion"]), status=str(z["status"]),
            stats=json.loads(str(z["stats"])),
            block_time=z["block_time"].astype(float) if "block_time" in z.files else None,
            block_energy=z["block_energy"].astype(float) if "block_energy" in z.files
            else None,
            casing_point=z["casing_point"].astype(float) if "casing_point" in z.files
            else None,
            casing_point_angle=float(z["casing_point_angle"])
            if "casing_point_angle" in z.files else 0.0)
