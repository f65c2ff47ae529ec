"""What the plots read: small frozen records of results computed elsewhere.

Nothing here computes: :class:`SweepTable` is the sweep of ``out/summary.json`` as arrays, and
:class:`TimeHistory` is one simulated speed (the modal coordinates, every blade's gap and
contact force over time). Both check their shapes on construction.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["MOTIONS", "SweepTable", "TimeHistory"]

#: the motion classes of MODEL.md 1, in the order the plots list them
MOTIONS = ("damped", "sustained", "divergent", "permanent_contact")


def _check_motions(motion, where: str) -> None:
    bad = sorted({m for m in motion if m not in MOTIONS})
    if bad:
        raise ValueError(f"{where}: unknown motion {bad}, expected one of {MOTIONS}")


@dataclass(frozen=True)
class SweepTable:
    """The speed sweep, one entry per rotation speed.

    Parameters
    ----------
    omega : (s,) rad/s, rotation speeds, increasing.
    motion : (s,) str, motion class of each run (:data:`MOTIONS`).
    max_amplitude_casing, max_amplitude_disk : (s,) m, largest radial displacement.
    contact_fraction : (s,) fraction of the time steps with at least one blade in contact.
    """

    omega: np.ndarray
    motion: tuple[str, ...]
    max_amplitude_casing: np.ndarray
    max_amplitude_disk: np.ndarray
    contact_fraction: np.ndarray

    def __post_init__(self):
        n = len(self.omega)
        if self.omega.ndim != 1 or n == 0:
            raise ValueError("SweepTable: omega must be a non-empty 1D array")
        for name in ("max_amplitude_casing", "max_amplitude_disk", "contact_fraction"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"SweepTable: {name} must have shape ({n},)")
        if len(self.motion) != n:
            raise ValueError(f"SweepTable: motion must have {n} entries")
        _check_motions(self.motion, "SweepTable")
        if np.any(np.diff(self.omega) <= 0):
            raise ValueError("SweepTable: omega must be strictly increasing")

    @classmethod
    def from_records(cls, records: Iterable[Mapping], *, source: str = "sweep") -> SweepTable:
        """Build from the ``"sweep"`` list of out/summary.json (dicts with the field names).

        ``source`` names where the records came from in error messages.
        """
        records = sorted(records, key=lambda r: float(r["omega"]))
        keys = ("omega", "motion", "max_amplitude_casing", "max_amplitude_disk",
                "contact_fraction")
        for i, rec in enumerate(records):
            missing = [k for k in keys if k not in rec]
            if missing:
                raise ValueError(f"{source}[{i}]: missing {missing}")
        col = {k: np.array([float(r[k]) for r in records]) for k in keys if k != "motion"}
        return cls(motion=tuple(str(r["motion"]) for r in records), **col)

    def __len__(self) -> int:
        return len(self.omega)


@dataclass(frozen=True)
class TimeHistory:
    """One run at one rotation speed, sampled at the output rate.

    Parameters
    ----------
    omega : rad/s, rotation speed.
    time : (n,) s.
    q : (n, 4) modal coordinates [q_c1, q_c2, q_b1, q_b2] (mass-normalised units).
    gap : (n, N) m, every blade's tip gap.
    normal_force : (n, N) N, every blade's contact force (>= 0).
    motion : motion class of the run (:data:`MOTIONS`), or "" when not classified.
    """

    omega: float
    time: np.ndarray
    q: np.ndarray
    gap: np.ndarray
    normal_force: np.ndarray
    motion: str = ""

    def __post_init__(self):
        n = self.time.shape[0]
        if self.time.ndim != 1 or n < 2:
            raise ValueError("TimeHistory: time must be 1D with at least 2 samples")
        if self.q.shape != (n, 4):
            raise ValueError(f"TimeHistory: q must be ({n}, 4), got {self.q.shape}")
        if self.gap.ndim != 2 or self.gap.shape[0] != n:
            raise ValueError(f"TimeHistory: gap must be ({n}, N), got {self.gap.shape}")
        if self.normal_force.shape != self.gap.shape:
            raise ValueError("TimeHistory: normal_force must have the shape of gap")
        if self.motion:
            _check_motions((self.motion,), "TimeHistory")

    @property
    def n_blades(self) -> int:
        return self.gap.shape[1]
