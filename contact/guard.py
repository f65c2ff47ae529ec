"""Guard rails: the regions of the stability and accuracy atlas where a method fails.

The atlas (bench/atlas.py, docs/atlas.md) runs every contact treatment on the pair, the
default and the full-order bases of the paper case over the time step, the friction
coefficient and the penalty stiffness, against the converged full-order reference. Each
:data:`REGIONS` entry states one region where runs blew up or gave the wrong verdict, as a
test on a run's :class:`Setup`, with what the atlas measured there and what to choose
instead. :func:`warnings` gives the lines for a setup; :func:`sweep_warnings` those of a
finished sweep, with its solver failures. ``modalrub show`` and the report print them, each
starting with ``warning:``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

__all__ = ["REGIONS", "Region", "Setup", "failure_warnings", "setup_of_case", "setup_of_sweep",
           "sweep_warnings", "warnings"]


@dataclass(frozen=True)
class Setup:
    """What decides where a run stands in the atlas.

    method : "lagrange", "lcp" or "penalty"; basis : "pair", "cutoff", "family",
    "craig-bampton" or "full" (model ``beam-full``); friction : mu; step_ratio : the largest
    h / h_crit of the sweep (None when not known yet: the regions that need it are skipped);
    penalty_stiffness : N/m.
    """

    method: str
    basis: str
    friction: float
    step_ratio: float | None = None
    penalty_stiffness: float = 1e8


@dataclass(frozen=True)
class Region:
    """name; applies(setup) -> bool; finding: what the atlas measured; alternative: what to
    choose instead."""

    name: str
    applies: Callable[[Setup], bool]
    finding: str
    alternative: str


def _ratio_above(limit: float) -> Callable[[Setup], bool]:
    return lambda s: s.step_ratio is not None and s.step_ratio > limit


REGIONS: tuple[Region, ...] = (
    Region("pair basis with lagrange and friction",
           lambda s: s.basis == "pair" and s.method == "lagrange" and s.friction >= 0.5,
           "the paper's projected correction leaves the modal gaps open; at mu >= 0.5 the "
           "runs diverge at damped and interacting speeds alike, where the full order is "
           "damped",
           "contact.method = \"lcp\" for the pair, or the default basis "
           "(rom.basis = \"craig-bampton\")"),
    Region("pair basis near the critical speed",
           lambda s: s.basis == "pair",
           "the pair misses the rub: damped at 335 rad/s (0.98 Omega_ct of the paper case) "
           "where the full order is sustained, with every treatment and step",
           "rom.basis = \"craig-bampton\" (the default)"),
    Region("penalty law on the pair with friction",
           lambda s: s.basis == "pair" and s.method == "penalty" and s.friction >= 0.5,
           "the runs diverge at mu >= 0.5 where the full order is damped",
           "contact.method = \"lcp\" for the pair"),
    Region("soft penalty law",
           lambda s: s.method == "penalty" and s.penalty_stiffness < 1e10,
           "below 1e10 N/m the penetration (0.7 mm at 1e8 N/m) changes the verdict or the "
           "contact fraction: 1e6 N/m misses the rub, 1e8 N/m finds it with 52% of the steps "
           "in contact against 84%",
           "contact.method = \"lagrange\" (exact multipliers), or "
           "contact.penalty_stiffness >= 1e10"),
    Region("time step at the stability limit",
           _ratio_above(0.9),
           "above 0.9 h_crit the atlas's runs are not reliable, and above 1 every basis "
           "blows up",
           "time.step = 0 with time.safety = 0.5 (the default)"),
)


def warnings(setup: Setup) -> list[str]:
    """One line per region the setup falls in: 'warning: NAME: FINDING; use ALTERNATIVE'."""
    return [f"warning: {r.name} (docs/atlas.md): {r.finding}; use {r.alternative}"
            for r in REGIONS if r.applies(setup)]


def setup_of_case(case) -> Setup:
    """The setup a case's keys give, before any run (the step ratio is not known yet)."""
    basis = "full" if case.model.type == "beam-full" else case.rom.basis
    return Setup(method=case.contact.method, basis=basis, friction=case.contact.friction,
                 penalty_stiffness=case.contact.penalty_stiffness)


def setup_of_sweep(info: Mapping) -> Setup:
    """The setup of a finished sweep, from its info (contact.sweep.run_sweep)."""
    steps, limit = info.get("steps") or [], info.get("stability_limit")
    ratio = max(steps) / limit if steps and limit else None
    basis = "full" if info.get("model") == "beam-full" else str(info.get("basis", "pair"))
    return Setup(method=str(info["method"]), basis=basis, friction=float(info["friction"]),
                 step_ratio=ratio, penalty_stiffness=float(info.get("penalty_stiffness",
                                                                     1e8)))


def failure_warnings(omega, solver_failures, method: str) -> list[str]:
    """One line for the speeds of a sweep whose contact solver failed (an iteration cap hit
    or a singular system: contact.kernel), or none."""
    failed = [(float(w), int(n)) for w, n in zip(omega, solver_failures, strict=True) if n > 0]
    if not failed:
        return []
    speeds = ", ".join(f"{w:g}" for w, _ in failed)
    remedy = "raise contact.lcp_iterations, or use contact.method = \"lagrange\"" \
        if method == "lcp" else "use a smaller time.step, or contact.method = \"lcp\""
    return [f"warning: the {method} contact solver failed in {sum(n for _, n in failed)} "
            f"steps at {len(failed)} speed(s) ({speeds} rad/s): an iteration cap was hit or "
            "the system was singular, and those runs are not solutions of the contact "
            f"problem; {remedy}"]


def sweep_warnings(omega, solver_failures, info: Mapping) -> list[str]:
    """The region lines of a finished sweep's setup and its solver failures' line."""
    return warnings(setup_of_sweep(info)) + failure_warnings(omega, solver_failures,
                                                             str(info["method"]))
