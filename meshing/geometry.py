"""The engine geometry: one source of truth for the blade shape and the radii.

Plain numpy, no gmsh: the beam model (``beam/``) and the gmsh meshes (``meshing/mesh.py``)
both draw the curved blade from :func:`blade_line`.

Frames and signs (docs/model.md 3.1): polar coordinates (r, theta), theta counter-clockwise, the
rotation Omega > 0 counter-clockwise. Blade j has its tip at (R_b, theta_j), theta_j =
2 pi j / N (j = 0 .. N-1), in the rotating frame.

Blade reference line, for xi in [0, 1] from root to tip (L the blade length, R_r = R_b - L):

    r(xi)     = R_r + L xi
    s(xi)     = -c lean L xi^2                       (tangential offset, an arc length)
    theta(xi) = theta_j + (s(xi) - s(1)) / r(xi)

so the tip sits exactly at (R_b, theta_j) and the root at theta_j + c lean L / R_r.
With c > 0 (the nominal design, c = 1) the root leads and the tip trails the rotation: a
friction force on the tip, which acts against the rotation, bends the blade further and pulls
the tip inward (the clearance opens). With c < 0 (the paper's "positive curvature") the same
force straightens the blade and pushes the tip outward (the clearance closes). c = 0 is a
straight radial blade.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BladedDisk", "Casing", "blade_line", "blade_angles"]


@dataclass(frozen=True)
class BladedDisk:
    """Geometry of the bladed disk (SI units).

    Parameters
    ----------
    n_blades : number of blades N.
    tip_radius : R_b, radius of the blade tips at rest (m).
    blade_length : L, root to tip along the radius (m); the root radius is R_b - L.
    blade_thickness : h_b, in-plane thickness across the blade (m).
    width : w, out-of-plane (axial) width (m).
    curvature : c, 0 straight, 1 nominal, negative for the opposite bending.
    lean : tangential tip offset at c = 1, as a fraction of the blade length.
    hub_radius : inner radius of the disk annulus (continuum model only, m).
    shank_thickness, shank_spacing, platform_thickness, platform_width, link_thickness,
    link_radius : the linked disk (continuum model only, m). All zero (the default): the disk
        is the solid annulus hub_radius <= r <= R_b - L. All positive: each blade stands on
        a platform (R_b - L - platform_thickness <= r <= R_b - L, platform_width wide as a
        chord at the root circle) carried by two radial shanks of in-plane thickness
        shank_thickness whose centre lines are shank_spacing apart at the root circle,
        clamped on the hub circle; at each end of the platform a leg of thickness
        link_thickness hangs down to a link, the arc strip link_radius +- link_thickness / 2
        that joins it to the neighbouring platform's leg (a U-shaped spring between
        neighbours).
    """

    n_blades: int
    tip_radius: float
    blade_length: float
    blade_thickness: float
    width: float
    curvature: float
    lean: float
    hub_radius: float
    shank_thickness: float = 0.0
    shank_spacing: float = 0.0
    platform_thickness: float = 0.0
    platform_width: float = 0.0
    link_thickness: float = 0.0
    link_radius: float = 0.0

    def __post_init__(self):
        if self.n_blades < 3:
            raise ValueError(f"n_blades must be at least 3, got {self.n_blades}")
        if not 0 < self.blade_length < self.tip_radius:
            raise ValueError("blade_length must lie in (0, tip_radius)")
        if not 0 < self.hub_radius < self.root_radius:
            raise ValueError("hub_radius must lie in (0, tip_radius - blade_length)")
        linked = [v > 0 for v in self._linked_values]
        if any(linked) and not all(linked):
            raise ValueError("shank_thickness, shank_spacing, platform_thickness, "
                             "platform_width, link_thickness and link_radius are all zero "
                             "(solid disk) or all positive (linked disk)")
        if self.linked and not (self.hub_radius < self.link_radius - self.link_thickness / 2
                                and self.link_radius + self.link_thickness / 2
                                < self.root_radius - self.platform_thickness):
            raise ValueError("the links must lie between hub_radius and the platforms")

    @property
    def _linked_values(self) -> tuple:
        return (self.shank_thickness, self.shank_spacing, self.platform_thickness,
                self.platform_width, self.link_thickness, self.link_radius)

    @property
    def linked(self) -> bool:
        """True for blades on linked platforms and shanks, False for the solid annulus."""
        return self.shank_thickness > 0

    @property
    def root_radius(self) -> float:
        return self.tip_radius - self.blade_length

    @property
    def sector_angle(self) -> float:
        """a = 2 pi / N (rad)."""
        return 2 * np.pi / self.n_blades


@dataclass(frozen=True)
class Casing:
    """Geometry of the casing ring (SI units).

    radius is R_c, the mean radius of the ring (the beam's neutral line); the contact surface
    of the continuum ring is its inner face, at R_c - thickness / 2.
    """

    radius: float
    thickness: float
    width: float

    def __post_init__(self):
        if not 0 < self.thickness < self.radius:
            raise ValueError("casing thickness must lie in (0, radius)")

    @property
    def inner_radius(self) -> float:
        return self.radius - self.thickness / 2

    @property
    def outer_radius(self) -> float:
        return self.radius + self.thickness / 2


def blade_angles(n_blades: int) -> np.ndarray:
    """Tip angles theta_j = 2 pi j / N, j = 0 .. N-1 (rad, rotating frame)."""
    return 2 * np.pi * np.arange(n_blades) / n_blades


def blade_line(disk: BladedDisk, xi: np.ndarray, theta_tip: float = 0.0) -> np.ndarray:
    """Points of a blade's reference line.

    Parameters
    ----------
    disk : the bladed disk.
    xi : (n,) positions along the blade, 0 at the root, 1 at the tip.
    theta_tip : the blade's tip angle theta_j (rad).

    Returns
    -------
    (n, 2) Cartesian coordinates (m).
    """
    xi = np.asarray(xi, dtype=float)
    length = disk.blade_length
    r = disk.root_radius + length * xi
    offset = -disk.curvature * disk.lean * length * (xi**2 - 1.0)  # s(xi) - s(1)
    theta = theta_tip + offset / r
    return np.stack([r * np.cos(theta), r * np.sin(theta)], axis=-1)
