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
    "craig-bampton" or "full" (model ``beam-full``); friction : mu; penalty_stiffness : N/m.
    (The step is not in it: inside the stability limit, up to 0.9 h_crit, the atlas found no
    step that failed where the same run at a smaller step did not, and a step at or above
    the limit is refused by contact.integrator.simulate.)
    """

    method: str
    basis: str
    friction: float
    penalty_stiffness: float = 1e8


@dataclass(frozen=True)
class Region:
    """name; applies(setup) -> bool; finding: what the atlas measured; alternative: what to
    choose instead."""

    name: str
    applies: Callable[[Setup], bool]
    finding: str
    alternative: str


# docs/atlas.md section 2 gives the rows behind each region (docs/data/atlas.jsonl)
REGIONS: tuple[Region, ...] = (
    Region("pair basis with lagrange at high friction",
           lambda s: s.basis == "pair" and s.method == "lagrange" and s.friction > 0.5,
           "at mu = 1 the paper's projected correction diverges at the derived step at 310 "
           "and 335 rad/s, where the full order is damped (mu = 0.5 was sound; between them "
           "the atlas has no point)",
           "contact.method = \"lcp\" with the pair, or the default rom.basis = "
           "\"auto\""),
    Region("pair basis at low friction",
           lambda s: s.basis == "pair" and s.friction < 0.5,
           "the pair misses the rub: damped at 335 rad/s (0.98 Omega_ct) where the full "
           "order is sustained with 84% of the steps in contact at mu = 0.1, with every "
           "treatment and step",
           "the default rom.basis = \"auto\""),
    Region("pair basis with the penalty law and friction",
           lambda s: s.basis == "pair" and s.method == "penalty" and s.friction >= 0.5,
           "at mu = 0.5 and 1 the runs diverge for k_p >= 1e7 N/m where the full order is "
           "damped",
           "contact.method = \"lcp\" with the pair"),
    Region("soft penalty law",
           lambda s: s.method == "penalty" and s.penalty_stiffness < 1e9,
           "on the default and full bases k_p <= 1e7 N/m misses the rub at mu = 0.1 and "
           "diverges at mu = 1 where the full order is damped; 1e8 N/m finds the rub with "
           "52 to 56% of the steps in contact against 84%, penetrating 0.7 to 0.9 mm",
           "contact.method = \"lagrange\" (exact multipliers), or "
           "contact.penalty_stiffness >= 1e9"),
    Region("reduced basis at very high friction",
           lambda s: s.basis != "full" and s.friction > 1.0,
           "at mu = 2 the full order diverges at 310 and 335 rad/s (friction feeds the "
           "motion); the default basis diverges at 310 but is damped at 335 rad/s, and the "
           "pair is damped at most steps (mu = 1 was sound; between them the atlas has no "
           "point)",
           "model.type = \"beam-full\" to check the verdicts at this friction"),
)


def warnings(setup: Setup) -> list[str]:
    """One line per region the setup falls in: 'warning: NAME: FINDING; use ALTERNATIVE'."""
    return [f"warning: {r.name} (docs/atlas.md): {r.finding}; use {r.alternative}"
            for r in REGIONS if r.applies(setup)]


def setup_of_case(case, *, map_point: bool = False) -> Setup:
    """The setup a case's keys give, before any run (rom.basis = "auto": the full order on
    the beam model's plain sweep, which its verdicts are, Craig-Bampton elsewhere: on the 2D
    model and in a study grid, whose points are ``map_point`` cases)."""
    plain = not (map_point or case.study.grid)
    if case.model.type == "beam-full" or (case.rom.basis == "auto" and
                                          case.model.type == "beam" and plain):
        basis = "full"
    else:
        basis = case.rom.built
    return Setup(method=case.contact.method, basis=basis, friction=case.contact.friction,
                 penalty_stiffness=case.contact.penalty_stiffness)


def setup_of_sweep(info: Mapping) -> Setup:
    """The setup of a finished sweep, from its info (contact.sweep.run_sweep; its verdicts
    the full order's when contact.checked ran it everywhere)."""
    v = info.get("verdicts") or {}
    full = info.get("model") == "beam-full" or v.get("route") == "direct" or \
        bool(v.get("escalated"))
    basis = "full" if full else str(info.get("basis", "pair"))
    return Setup(method=str(info["method"]), basis=basis, friction=float(info["friction"]),
                 penalty_stiffness=float(info.get("penalty_stiffness", 1e8)))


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
