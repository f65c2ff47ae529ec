"""The modal interface: what the contact integrator sees of a structure (numpy only)."""

from rom.files import atomic_path
from rom.modes import StructureModes, read_modes, write_modes

__all__ = ["StructureModes", "atomic_path", "read_modes", "write_modes"]
