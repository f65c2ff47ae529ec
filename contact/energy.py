"""What rubs, by modal energy: a run's energy by structure, nodal diameter and family.

Each mode of a cyclic structure carries one nodal diameter (its basis's label, rom.bases:
"nd p", "h p" where only the interface harmonic is known, the pair's k); within a diameter
the modes come in families, numbered from 1 by frequency (a cos/sin pair of equal frequency
is one family). The integrator keeps each mode's energy E_{n-1/2} (the scheme's, which the
energy audit closes; contact.kernel) averaged over blocks of one revolution
(contact.integrator.Run.block_energy). Summing the modes of a diameter gives the energy by
nodal diameter over time; its mean over the run's tail (the part the class is judged on,
contact.classify.tail_start) and each group's share of the total, casing and disk together,
say which pattern carries the motion: "casing ND 2 (61%), casing ND 4 (20%)".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from contact.classify import tail_start
from rom.interface import ModalInterface

__all__ = ["Diameters", "ModeGroups", "by_diameter", "energy_pattern", "group_frequencies",
           "mode_groups", "tail_energy", "zone_leaders"]

PARTS = ("casing", "disk")
_SAME = 1e-6  # relative frequency difference below which two modes are one family


@dataclass(frozen=True)
class ModeGroups:
    """Which group each of an interface's m modes (casing first) belongs to.

    part : (m,) 0 casing, 1 disk; nd : (m,) nodal diameter; family : (m,) 1, 2, ... by
    frequency within the structure's diameter.
    """

    part: np.ndarray
    nd: np.ndarray
    family: np.ndarray

    @property
    def top(self) -> int:
        """The highest nodal diameter of either structure."""
        return int(self.nd.max()) if self.nd.size else 0


def _diameter(label: str, k: int) -> int:
    word, _, value = label.partition(" ")
    if word == "pair":
        return k
    if word in ("nd", "h") and value.lstrip("-").isdigit():
        return abs(int(value))
    raise ValueError(f"mode label {label!r}: expected 'nd P', 'h P' or 'pair ...'")


def mode_groups(face: ModalInterface) -> ModeGroups:
    """Each mode's structure, nodal diameter (from the basis's labels; a structure without
    labels gets the interface harmonic of its radial pattern) and family."""
    part, nd, family = [], [], []
    for i, s in enumerate((face.casing, face.disk)):
        if s.labels:
            d = np.array([_diameter(lab, face.k) for lab in s.labels], dtype=np.int64)
        else:
            power = np.abs(np.fft.rfft(s.radial, axis=0)) ** 2  # (n // 2 + 1, m)
            d = np.argmax(power, axis=0).astype(np.int64)
        f = np.zeros(s.n_modes, dtype=np.int64)
        for p in np.unique(d):
            idx = np.flatnonzero(d == p)
            idx = idx[np.argsort(s.omega[idx], kind="stable")]
            w = s.omega[idx]
            new = np.concatenate([[True], np.diff(w) > _SAME * np.maximum(w[1:], 1e-300)])
            f[idx] = np.cumsum(new)
        part.append(np.full(s.n_modes, i, dtype=np.int64))
        nd.append(d)
        family.append(f)
    return ModeGroups(part=np.concatenate(part), nd=np.concatenate(nd),
                      family=np.concatenate(family))


def group_frequencies(face: ModalInterface) -> dict:
    """{"casing": [[nd, family, omega], ...], "disk": [...]}: each group's frequency (rad/s,
    the mean of its modes'), as JSON lists (a sweep's info; rom.coincidence reads them as
    {(nd, family): omega})."""
    g = mode_groups(face)
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    out = {}
    for i, part in enumerate(PARTS):
        keys = sorted(set(zip(g.nd[g.part == i].tolist(), g.family[g.part == i].tolist(),
                              strict=True)))
        out[part] = [[nd, fam, float(omega[(g.part == i) & (g.nd == nd) &
                                            (g.family == fam)].mean())] for nd, fam in keys]
    return out


def by_diameter(energy: np.ndarray, groups: ModeGroups, top: int | None = None) -> np.ndarray:
    """(..., 2, top + 1) the energies ``energy`` (..., m) summed by structure and nodal
    diameter (``top`` default: the groups' highest diameter)."""
    top = groups.top if top is None else top
    energy = np.asarray(energy, dtype=float)
    out = np.zeros(energy.shape[:-1] + (2, top + 1))
    np.add.at(np.moveaxis(out, (-2, -1), (0, 1)), (groups.part, groups.nd),
              np.moveaxis(energy, -1, 0))
    return out


@dataclass(frozen=True)
class Diameters:
    """A run's tail energy by group (J, the mean over the tail's blocks).

    by_nd : (2, top + 1) casing and disk by nodal diameter; by_family : {(part, nd, family):
    J} for every group with energy.
    """

    by_nd: np.ndarray
    by_family: dict

    @property
    def total(self) -> float:
        return float(self.by_nd.sum())


def tail_energy(block_time: np.ndarray, block_energy: np.ndarray, time: np.ndarray,
                groups: ModeGroups, samples: np.ndarray | None = None) -> Diameters:
    """The mean energy of each group over the run's tail: the blocks (``block_time`` their
    starts, ``block_energy`` (B, m) each mode's mean over its ``samples`` (B,), default
    equal) that start in the tail of the outputs ``time`` (the last block where none does),
    each weighted by its samples (a run's last block is in general a partial one)."""
    if not len(block_time):
        return Diameters(np.zeros((2, groups.top + 1)), {})
    inside = block_time >= tail_start(time)
    if not inside.any():
        inside[-1] = True
    weight = np.ones(len(block_time)) if samples is None else np.asarray(samples, float)
    mean = np.average(block_energy[inside], axis=0, weights=weight[inside])
    fam = {}
    for key in sorted(set(zip(groups.part.tolist(), groups.nd.tolist(),
                              groups.family.tolist(), strict=True))):
        sel = (groups.part == key[0]) & (groups.nd == key[1]) & (groups.family == key[2])
        fam[key] = float(mean[sel].sum())
    return Diameters(by_diameter(mean, groups), fam)


def energy_pattern(d: Diameters, *, families: bool = False, top: int = 3,
                   floor: float = 0.05) -> str:
    """The leading groups of ``d`` with their shares of the total: "casing ND 2 (61%),
    casing ND 4 (20%)" (at most ``top``, each at least ``floor``; "" without energy); with
    ``families``, by family: "casing ND 2 family 1 (58%)"."""
    total = d.total
    if not total > 0:
        return ""
    if families:
        items = [((p, n, f), e) for (p, n, f), e in d.by_family.items()]
    else:
        items = [((p, n), float(d.by_nd[p, n])) for p in range(2)
                 for n in range(d.by_nd.shape[1])]
    items = sorted(items, key=lambda kv: -kv[1])[:top]

    def name(key) -> str:
        words = f"{PARTS[key[0]]} ND {key[1]}"
        return words + (f" family {key[2]}" if families else "")

    return ", ".join(f"{name(key)} ({100 * e / total:.0f}%)" for key, e in items
                     if e >= floor * total)


def zone_leaders(motion, tables, *, top: int = 3) -> list[tuple[list[int], list[tuple]]]:
    """The interacting zones of a sweep (runs of neighbouring speeds whose motion is not
    damped and whose tail table is known) with their leading groups: [(the zone's indices,
    [(part name, nd, mean share over the zone's speeds), ...] at most ``top``)].
    ``tables``: each speed's tail_energy_nd ((2, D + 1), None or NaN where not recorded)."""
    out, zone = [], []
    for i in [*range(len(motion)), None]:
        known = i is not None and tables[i] is not None and np.isfinite(tables[i]).all()
        if known and motion[i] != "damped":
            zone.append(i)
            continue
        if zone:
            mean = np.zeros_like(np.asarray(tables[zone[0]], dtype=float))
            for j in zone:
                t = np.asarray(tables[j], dtype=float)
                mean += t / (t.sum() or 1.0) / len(zone)
            best = np.argsort(-mean, axis=None, kind="stable")[:top]
            out.append((zone, [(PARTS[p], int(n), float(mean[p, n])) for p, n in
                               zip(*np.unravel_index(best, mean.shape), strict=True)]))
            zone = []
    return out
