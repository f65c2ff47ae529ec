"""Blade-tip / casing contact on the modal interface: integrators, classification, results.

Sees the structures only through ``rom.ModalInterface``. The result-reading API for plots
and reports is in :mod:`contact.results` (``read_sweep``, ``SweepResult``, ``Row``) and
:mod:`contact.encoding` (``SimulationResult``, ``read_simulation``: one run's file).
"""

from contact._numba_cache import use_writable_numba_cache

use_writable_numba_cache()  # before any kernel is compiled

from contact.encoding import (  # noqa: E402
    MOTIONS,
    RESULT_FORMAT_VERSION,
    STATUSES,
    SimulationResult,
    read_simulation,
    write_simulation,
)
from contact.results import SweepResult, read_sweep, simulation_filename, write_sweep  # noqa: E402

__all__ = ["MOTIONS", "RESULT_FORMAT_VERSION", "STATUSES", "SimulationResult", "SweepResult",
           "read_simulation", "read_sweep", "simulation_filename", "write_simulation",
           "write_sweep"]
