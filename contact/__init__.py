"""Blade-tip / casing contact on the modal interface: integrators, classification, results.

Sees the structures only through ``rom.ModalInterface``. The result-reading API for plots
and reports is in :mod:`contact.results` (``read_sweep``, ``SweepResult``,
``SimulationResult``).
"""

from contact._numba_cache import use_writable_numba_cache

use_writable_numba_cache()  # before any kernel is compiled

from contact.results import (  # noqa: E402
                             MOTIONS,
                             RESULT_FORMAT_VERSION,
                             STATUSES,
                             SimulationResult,
                             SweepResult,
                             read_simulation,
                             read_sweep,
                             simulation_filename,
                             write_simulation,
                             write_sweep,
)

__all__ = ["MOTIONS", "RESULT_FORMAT_VERSION", "STATUSES", "SimulationResult", "SweepResult",
           "read_simulation", "read_sweep", "simulation_filename", "write_simulation",
           "write_sweep"]
