"""Parametric engine geometry (plain numpy) and its gmsh meshes (``meshing.mesh``, needs gmsh)."""

from meshing.geometry import BladedDisk, Casing, blade_angles, blade_line

__all__ = ["BladedDisk", "Casing", "blade_angles", "blade_line"]
