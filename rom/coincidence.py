"""Coincidences: the rotation speeds at which a casing wave meets a disk family.

The casing's wave cos(h beta -+ wc t) of h nodal diameters (fixed frame), seen by the N blade
tips at beta_j = Omega t + theta_j (theta_j = 2 pi j / N), is over the blades the pattern
cos(h theta_j + (h Omega -+ wc) t). Since cos(h theta_j) = cos((h - s N) theta_j), that is
nodal diameter p = fold(h, N) round the disk (rom.bases.fold: h = s N +- p, aliasing at the
blade tips): the casing's h = k, N - k, N + k, ... all drive the disk's k-family. It drives
a disk family of p diameters at its frequency wd (rotating frame) when |h Omega -+ wc| = wd:

- Omega = (wc + wd) / h: the casing's forward wave; at h = p = k it is the paper's
  Omega_ct (rom.interface.critical_speed), where the casing's forward wave and the disk's
  counter-rotating one travel together in the fixed frame;
- Omega = (wc - wd) / h (wc > wd): the casing's forward wave, above its speed;
- Omega = (wd - wc) / h (wd > wc): the casing's backward wave.

Which of the disk's two waves is driven depends on the aliasing: with h = s N + p, the
first and third kinds drive its counter-rotating wave and the second its forward one; with
h = s N - p the blade tips reverse the pattern (cos(h theta_j + x) = cos(-p theta_j + x)),
and each kind drives the other wave. Only at h = p do the two driven waves travel at one
speed in the fixed frame (wc / h = Omega - wd / p), the paper's picture. A coincidence is
first-order when h = p (no aliasing). These are the linear structures'
coincidences; which of them a rub feeds is what a run's modal energy by nodal diameter tells
(contact.energy).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from rom.bases import fold

__all__ = ["KINDS", "Coincidence", "coincidences", "in_range"]

KINDS = ("(wc + wd)/h", "(wc - wd)/h", "(wd - wc)/h")


@dataclass(frozen=True)
class Coincidence:
    """A rotation speed at which a casing wave meets a disk family (module docstring).

    speed : rad/s; casing_nd, casing_family; disk_nd (fold(casing_nd, N)), disk_family
    (families numbered 1, 2, ... by frequency); kind : one of :data:`KINDS`;
    casing_frequency, disk_frequency : rad/s, wc (fixed frame) and wd (rotating frame).
    """

    speed: float
    casing_nd: int
    casing_family: int
    disk_nd: int
    disk_family: int
    kind: str
    casing_frequency: float = float("nan")
    disk_frequency: float = float("nan")

    @property
    def first_order(self) -> bool:
        """The two diameters are the same: no aliasing through the blade tips."""
        return self.casing_nd == self.disk_nd

    def label(self) -> str:
        """"casing ND 18 / disk ND 4 family 1"."""
        fam = f" family {self.casing_family}" if self.casing_family > 1 else ""
        return (f"casing ND {self.casing_nd}{fam} / disk ND {self.disk_nd} family "
                f"{self.disk_family}")


def coincidences(casing: Mapping, disk: Mapping, n_blades: int,
                 speeds: tuple[float, float], *,
                 kinds: tuple[str, ...] = KINDS[:1]) -> list[Coincidence]:
    """Every coincidence of ``kinds`` between the casing's and the disk's families within
    the speed range ``speeds`` (rad/s, both ends included), in ascending speed.

    ``casing``, ``disk``: {(nodal diameter, family): omega (rad/s)}; the casing's diameter 0
    carries no travelling wave and is left out.
    """
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"coincidences: kinds must be among {KINDS}, got {sorted(unknown)}")
    lo, hi = speeds
    out = []
    for (h, cf), wc in casing.items():
        if h <= 0:
            continue
        p = fold(int(h), n_blades)
        for (nd, df), wd in disk.items():
            if nd != p:
                continue
            for kind, speed in zip(KINDS, ((wc + wd) / h, (wc - wd) / h, (wd - wc) / h),
                                   strict=True):
                if kind in kinds and lo <= speed <= hi:
                    out.append(Coincidence(float(speed), int(h), int(cf), p, int(df), kind,
                                           float(wc), float(wd)))
    return sorted(out, key=lambda c: (c.speed, c.casing_nd, c.casing_family, c.disk_family))


def in_range(frequencies: Mapping, n_blades: int, speeds, *, margin: float = 0.05,
             kinds: tuple[str, ...] = KINDS, max_family: int = 2) -> list[Coincidence]:
    """The coincidences of ``kinds`` within the swept ``speeds`` widened by ``margin`` of
    their span each side, between families up to ``max_family`` of each structure (a full
    order holds dozens per diameter: the blades' high modes, which meet some casing wave at
    almost any speed); ``frequencies`` as a sweep's info holds them
    (contact.energy.group_frequencies: {"casing": [[nd, family, omega], ...], "disk": ...})."""
    lo, hi = min(speeds), max(speeds)
    pad = margin * (hi - lo) if hi > lo else margin * hi
    groups = [{(int(nd), int(fam)): float(w) for nd, fam, w in frequencies[part]
               if fam <= max_family} for part in ("casing", "disk")]
    return coincidences(*groups, n_blades, (lo - pad, hi + pad), kinds=kinds)
