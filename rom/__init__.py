"""The modal interface: what the contact integrator sees of a structure (numpy only)."""

from rom.bases import BASIS_KINDS, Basis, interface_rows, structure_basis
from rom.build import (
                       build_interface,
                       full_interface,
                       orient_pair,
                       pattern_coefficients,
                       reduced_interface,
                       spectral_slopes,
)
from rom.files import atomic_path
from rom.interface import (
                       INTERFACE_FORMAT_VERSION,
                       ModalInterface,
                       StructureInterface,
                       critical_speed,
                       read_interface,
                       write_interface,
)
from rom.modes import ModeSet, StructureModes, read_modes, write_modes

__all__ = ["BASIS_KINDS", "Basis", "INTERFACE_FORMAT_VERSION", "ModalInterface",
           "ModeSet", "StructureInterface", "StructureModes", "atomic_path", "build_interface",
           "critical_speed", "full_interface", "interface_rows", "orient_pair",
           "pattern_coefficients", "read_interface", "read_modes", "reduced_interface",
           "spectral_slopes", "structure_basis", "write_interface", "write_modes"]
