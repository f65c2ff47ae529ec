"""modalrub: blade-tip / casing modal interaction, case by case.

The command line is ``modalrub.cli``; from Python (``modalrub.api``)::

    import modalrub

    case = modalrub.Case.load("cases/paper-n22-k4")
    case.run(jobs=2)
    rows = case.results().rows
"""

from modalrub.api import Case, Results, RunFailed, StaleResults
from modalrub.errors import CaseError, InputError

__all__ = ["Case", "CaseError", "InputError", "Results", "RunFailed", "StaleResults"]
