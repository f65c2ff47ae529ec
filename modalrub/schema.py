"""The case format: every key of case.toml with its type, unit, default, range and meaning.

A case file is TOML with the sections below. Each section is a frozen dataclass whose fields
carry their schema in ``metadata`` (see :func:`key`); ``modalrub.loading.load_case`` reads a
file into a :class:`Case`, and every problem is a ``modalrub.errors.CaseError`` that names the
file, the key and what was expected. ``modalrub schema`` prints this reference
(``modalrub.reference``); docs/case-format.md is generated from it.

Defaults are the paper's (Legrand et al. 2009, Table 1, docs/model.md section 2) where the paper
gives a value; the rest are ours and say where they come from.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

from contact.plan import ENSEMBLE_MEMBERS, METHODS, SCHEMES
from rom.bases import BASIS_KINDS
from rom.files import content_digest

__all__ = ["LINKED_KEYS", "MAP_KEYS", "SECTIONS", "Case", "dotted_keys", "expected",
           "format_value", "format_values", "key"]

# the study keys that make a map (not read by the stages of the case's own sweep)
MAP_KEYS = ("grid", "adaptive", "refine_tolerance")
# the rom keys of rom.basis = "auto"'s route (read by the simulate stage alone: the modes and
# rom stages build its Craig-Bampton basis, Rom.built)
AUTO_KEYS = ("basis", "auto_tolerance", "auto_direct_ratio")
# the linked disk's keys (2D model only): all zero, or all positive
LINKED_KEYS = ("shank_thickness", "shank_spacing", "platform_thickness", "platform_width",
               "link_thickness", "link_radius")


def key(default, unit: str, doc: str, *, low=None, high=None, choices=None, low_open=False):
    """A schema entry: a dataclass field whose metadata holds unit, range and description.

    ``low``/``high`` bound numbers (inclusive; ``low_open`` makes the lower bound strict);
    ``choices`` lists the allowed strings.
    """
    meta = {"unit": unit, "doc": doc, "low": low, "high": high, "choices": choices,
            "low_open": low_open}
    if isinstance(default, list):
        return field(default_factory=lambda: tuple(default), metadata=meta)
    if isinstance(default, dict):  # a study grid: ((dotted key, (values...)), ...)
        return field(default_factory=lambda: tuple(default.items()), metadata=meta)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class Model:
    """Which structural model, and which nodal diameter is studied."""

    type: str = key("beam", "-", "structural model: the paper's 1D beams reduced to modes "
                    "('beam'), the same beams in physical coordinates without reduction "
                    "('beam-full', the reference), or the 2D continuum ('fem')",
                    choices=("beam", "beam-full", "fem"))
    nodal_diameter: int = key(4, "-", "k, the nodal diameter of the retained mode pairs",
                              low=2)
    casing_max_k: int = key(10, "-", "highest casing nodal diameter in the frequency table",
                            low=2, high=40)


@dataclass(frozen=True)
class Disk:
    """The bladed disk: geometry (docs/model.md 3.1) and material (Table 1)."""

    n_blades: int = key(22, "-", "number of blades N (Table 1)", low=5, high=400)
    tip_radius: float = key(0.4795, "m", "R_b, blade tip radius at rest (Table 1)",
                            low=0, low_open=True)
    blade_length: float = key(0.2, "m", "blade length root to tip; not in the paper, "
                              "chosen with the springs so that the beam model gives its "
                              "critical speeds for k = 3, 4, 5 (docs/calibration.md)",
                              low=0, low_open=True)
    blade_thickness: float = key(0.01, "m", "h_b, in-plane blade thickness (Table 1)",
                                 low=0, low_open=True)
    width: float = key(0.1, "m", "w, out-of-plane width (Table 1)", low=0, low_open=True)
    curvature: float = key(1.0, "-", "blade curvature c: 0 straight, 1 nominal (the paper's "
                           "100%), negative for the opposite bending", low=-2.0, high=2.0)
    lean: float = key(0.2, "-", "tangential tip offset at c = 1, as a fraction of the blade "
                      "length; not in the paper, fixed before the spring calibration "
                      "(docs/calibration.md)", low=0, high=1.0)
    hub_radius: float = key(0.2, "m", "inner radius of the disk annulus, clamped (2D model "
                            "only)", low=0, low_open=True)
    shank_thickness: float = key(0.0, "m", "2D model only: in-plane thickness of the two "
                                 "radial shanks that carry each blade's platform from the hub; "
                                 "0 with the other linked-disk keys: the solid annulus "
                                 "(docs/fem.md, the linked disk)", low=0.0)
    shank_spacing: float = key(0.0, "m", "2D model only: distance between the two shanks' "
                               "centre lines at the root circle", low=0.0)
    platform_thickness: float = key(0.0, "m", "2D model only: radial thickness of the "
                                    "platform under each blade root", low=0.0)
    platform_width: float = key(0.0, "m", "2D model only: width of the platform (a chord at "
                                "the root circle)", low=0.0)
    link_thickness: float = key(0.0, "m", "2D model only: thickness of the U-shaped links "
                                "between neighbouring platforms (legs and arc)", low=0.0)
    link_radius: float = key(0.0, "m", "2D model only: mean radius of the links' arcs", low=0.0)
    young: float = key(210e9, "Pa", "Young's modulus E (Table 1, steel)", low=0, low_open=True)
    density: float = key(7800.0, "kg/m^3", "density rho (Table 1)", low=0, low_open=True)
    poisson: float = key(0.3, "-", "Poisson's ratio (not in the paper; 2D model only)",
                         low=0.0, high=0.49)
    damping: float = key(0.005, "-", "modal damping ratio xi (Table 1)", low=0.0, high=1.0)


@dataclass(frozen=True)
class CasingSection:
    """The casing ring: geometry and material (Table 1)."""

    radius: float = key(0.4895, "m", "R_c, mean radius of the ring (Table 1)",
                        low=0, low_open=True)
    thickness: float = key(0.01, "m", "h_c, radial thickness (Table 1)", low=0, low_open=True)
    width: float = key(0.1, "m", "w, out-of-plane width (Table 1)", low=0, low_open=True)
    young: float = key(70e9, "Pa", "Young's modulus E (Table 1, aluminium)",
                       low=0, low_open=True)
    density: float = key(2800.0, "kg/m^3", "density rho (Table 1)", low=0, low_open=True)
    poisson: float = key(0.3, "-", "Poisson's ratio (not in the paper; 2D model only)",
                         low=0.0, high=0.49)
    damping: float = key(0.03, "-", "modal damping ratio xi (Table 1)", low=0.0, high=1.0)


@dataclass(frozen=True)
class Beam:
    """The 1D beam model's discretisation and the disk's spring network (docs/model.md 3.1)."""

    blade_nodes: int = key(10, "-", "nodes per blade (the paper's 10)", low=2, high=200)
    casing_elements: int = key(40, "-", "curved-beam elements on the casing (the paper's 40)",
                               low=8, high=2000)
    root_radial_stiffness: float = key(1e9, "N/m", "spring from each blade root to the "
                                       "shaft, radial (stiff, fixed before the calibration, "
                                       "docs/calibration.md)",
                                       low=0, low_open=True)
    root_tangential_stiffness: float = key(1.67e5, "N/m", "spring from each blade root to "
                                           "the shaft, tangential (calibrated to the paper's "
                                           "critical speeds, docs/calibration.md)", low=0,
                                           low_open=True)
    root_rotational_stiffness: float = key(1.49e4, "N m/rad", "rotational spring from each "
                                           "blade root to the shaft (calibrated, "
                                           "docs/calibration.md)", low=0, low_open=True)
    coupling_stiffness: float = key(4.85e5, "N/m", "spring between neighbouring blade "
                                    "roots, along their chord (calibrated, "
                                    "docs/calibration.md)", low=0.0)


@dataclass(frozen=True)
class Fem:
    """The 2D continuum model's discretisation (plane stress, dolfinx)."""

    element_order: int = key(2, "-", "Lagrange degree of the triangles", choices=(1, 2))
    disk_mesh_size: float = key(0.02, "m", "target element size in the disk (the default "
                                "mesh meets 0.5% on the retained pairs, docs/fem.md)",
                                low=0, low_open=True)
    blade_mesh_size: float = key(0.01, "m", "target element size in the blades",
                                 low=0, low_open=True)
    casing_mesh_size: float = key(0.01, "m", "target element size in the casing",
                                  low=0, low_open=True)
    sector: bool = key(True, "-", "solve each nodal diameter on one cyclic sector (false: the "
                       "full annulus)")
    casing_sectors: int = key(40, "-", "sectors of the casing mesh for its cyclic solve",
                              low=8, high=1000)
    corner_refinement: float = key(0.25, "-", "element size at the blade-root corners as a "
                                   "fraction of blade_mesh_size (a graded mesh at the "
                                   "re-entrant corners, docs/fem.md)", low=0.01, high=1.0)
    family_modes: int = key(3, "-", "modes per nodal diameter in the further mode families "
                            "(summary.json 'families'; the frequency table is the lowest)",
                            low=1, high=50)
    casing_interface_points: int = key(128, "-", "equally spaced points of the casing's "
                                       "contact surface in the modal interface (the FE field "
                                       "interpolated there; more than 2 model.nodal_diameter)",
                                       low=8, high=4096)


@dataclass(frozen=True)
class Rom:
    """The reduced basis that is integrated (docs/contact.md, section 2; rom/bases.py)."""

    basis: str = key("auto", "-", "'auto' (the default): on the beam model, the full order's "
                     "verdicts at the least cost: 'craig-bampton' checked a-posteriori against "
                     "the full order (the exact propagator at 800 steps per blade passage) at "
                     "every interacting speed, its neighbours and every fourth other speed, "
                     "every speed rerun with the full order when more than auto_tolerance of "
                     "them disagree; or, when the full order needs at most auto_direct_ratio "
                     "times Craig-Bampton's steps (so that the check would cost about as much "
                     "as the reference), the full order at every speed directly (docs/contact.md "
                     "2.6); on the 2D model and in a study grid, 'craig-bampton', unchecked "
                     "(show says so). "
                     "'craig-bampton': the blade-tip and casing "
                     "contact dof kept physical (static constraint modes), plus "
                     "fixed-interface modes below fixed_interface_frequency: the cheapest "
                     "basis whose verdicts match the full-order reference on the paper's "
                     "k = 4 sweep, not beyond it (docs/contact.md 2.7); "
                     "'pair': the k-nodal-diameter pair of each structure (the paper's "
                     "model); 'cutoff': every mode below max_frequency; 'family': the modes "
                     "the N blade tips couple to k (the disk's k-family, the casing's "
                     "harmonics k, N - k, N + k, ...) below max_frequency. On the beam "
                     "model all but 'pair' are dense solves of the whole structure; the 2D "
                     "model computes them one nodal diameter at a time on its sector "
                     "(docs/fem.md); model.type = 'beam-full' integrates every mode "
                     "whatever the basis",
                     choices=(*BASIS_KINDS, "auto"))
    auto_tolerance: int = key(0, "-", "'auto': how many checked speeds may disagree (damped "
                              "against interacting) before every speed is rerun with the "
                              "full order", low=0)
    auto_direct_ratio: float = key(3.0, "-", "'auto': the full order runs every speed "
                                   "directly, without the basis, when its steps over the "
                                   "sweep are at most this many times Craig-Bampton's (0: "
                                   "always the check). On the validation set the check ran the "
                                   "full order at 97% of the speeds of the sweeps that rub "
                                   "(76 of 78) and at 31% of the damped ones, so it saves time "
                                   "only on sweeps damped almost everywhere; on the paper's "
                                   "machine the full order needs 2.3 times the steps and its "
                                   "sweep takes 1.8 times as long (docs/contact.md 2.6)",
                                   low=0.0)
    max_frequency: float = key(1e4, "rad/s", "highest mode kept by 'cutoff' and 'family'",
                               low=0, low_open=True)
    fixed_interface_frequency: float = key(0.0, "rad/s", "highest fixed-interface mode of "
                                           "'craig-bampton' (0: the constraint modes alone, "
                                           "the cheapest basis that agrees with the "
                                           "full-order reference on the paper's k = 4 "
                                           "sweep, docs/contact.md)",
                                           low=0.0)
    casing_max_frequency: float = key(4e5, "rad/s", "2D model only: highest casing mode of "
                                      "'craig-bampton' (the continuum ring's contact face is "
                                      "not condensed: its constraint modes reach through the "
                                      "thickness, ~5e6 rad/s; the beam ring's modes end near "
                                      "4e5 rad/s)", low=0, low_open=True)

    @property
    def built(self) -> str:
        """The basis the modes and rom stages build: 'auto' builds 'craig-bampton' (its
        cheap basis; the full order, when it runs, comes from the modes files)."""
        return "craig-bampton" if self.basis == "auto" else self.basis

    def structure(self) -> dict:
        """The keys the modes and rom stages read: the basis built, not the route keys of
        'auto' (a change of those reruns the simulate stage alone)."""
        data = dataclasses.asdict(self)
        for k in AUTO_KEYS:
            data.pop(k)
        return {"basis": self.built, **data}


@dataclass(frozen=True)
class Contact:
    """Blade-tip / casing contact (docs/model.md 4)."""

    clearance: float = key(0.01, "m", "g0, radial gap at rest, R_c - R_b in the paper",
                           low=0, low_open=True)
    friction: float = key(0.1, "-", "Coulomb friction coefficient mu (pure sliding)", low=0.0,
                          high=5.0)
    method: str = key("lagrange", "-", "contact treatment: forward-increment Lagrange "
                      "multipliers by an active-set solve ('lagrange'; with the pair basis "
                      "the paper's correction in physical interface coordinates, with the "
                      "richer bases the basis's own exact multipliers), the same "
                      "complementarity problem in the reduced space by projected "
                      "Gauss-Seidel ('lcp', the most accurate with the pair basis), or a "
                      "penalty law ('penalty'); docs/contact.md",
                      choices=METHODS)
    penalty_stiffness: float = key(1e8, "N/m", "contact stiffness of the penalty law",
                                   low=0, low_open=True)
    lcp_iterations: int = key(200, "-", "iteration cap of the 'lcp' Gauss-Seidel sweeps per "
                              "contact step; a step that reaches it is recorded as a solver "
                              "failure (summary.json's solver_failures, a warning in show and "
                              "the report)", low=1)


@dataclass(frozen=True)
class Excitation:
    """The pulse that starts contact (docs/model.md 4.4): a constant force on q_c1."""

    pulse_amplitude: float = key(0.0, "N", "modal force on q_c1 during the pulse (not in "
                                 "the paper); 0 derives it from pulse_reach", low=0.0)
    pulse_reach: float = key(2.0, "-", "when pulse_amplitude = 0: the force is the one whose "
                             "free casing response peaks at this multiple of the clearance "
                             "(so that the pulse starts contact)", low=0, low_open=True)
    pulse_duration: float = key(1e-4, "s", "pulse length (the paper's 100 microseconds)",
                                low=0, low_open=True)


@dataclass(frozen=True)
class Time:
    """Explicit time integration (docs/model.md 4.2)."""

    step: float = key(0.0, "s", "time step h; 0 derives it: h = min(safety * 2 / omega_max, "
                      "T_pass / steps_per_passage), the passage bound alone with the exact "
                      "scheme", low=0.0)
    safety: float = key(0.5, "-", "fraction of the stability limit 2/omega_max used when "
                        "step = 0", low=0, high=1.0, low_open=True)
    steps_per_passage: int = key(100, "-", "when step = 0, the step is also at most the "
                                 "blade passing period 2 pi / (N Omega) over this number "
                                 "(accuracy: the stability limit of a reduced model is far "
                                 "longer)", low=1, high=100000)
    revolutions: float = key(200.0, "rev", "duration in rotor revolutions at each speed",
                             low=0, low_open=True)
    duration: float = key(0.0, "s", "duration in seconds; overrides revolutions when > 0",
                          low=0.0)
    output_rate: float = key(20000.0, "Hz", "rate at which results are kept", low=0,
                             low_open=True)
    max_extension: float = key(2.0, "-", "a run whose class has not settled (not the same "
                               "at half its length and at its end, or its tail growth or "
                               "contact near a rule's threshold) goes on by half-length "
                               "stretches up to this multiple of its length; 1: a fixed "
                               "length; docs/contact.md", low=1.0, high=100.0)
    scheme: str = key("central", "-", "each mode's time scheme: central differences "
                      "('central', stable below 2 / omega_max), or the exact propagator of "
                      "the damped mode ('exact', no stability limit: the step is the "
                      "steps_per_passage bound, which should then be 400 or more; not with "
                      "the penalty law nor the pair's physical correction); docs/contact.md",
                      choices=SCHEMES)


@dataclass(frozen=True)
class Study:
    """The speed sweep."""

    speed_unit: str = key("rad/s", "-", "unit of speeds, speed_start and speed_stop: 'rad/s', "
                          "'rpm' (revolutions per minute, as an engine's speeds are given), "
                          "or 'critical' for fractions of the analytic critical speed "
                          "Omega_ct = (omega_c + omega_bd) / k of the case's own modes (the "
                          "sweep then follows Omega_ct when the structure changes); results "
                          "are in rad/s, with rpm and Omega/Omega_ct beside them",
                          choices=("rad/s", "rpm", "critical"))
    speeds: list = key([], "speed_unit", "explicit list of rotation speeds; overrides the range")
    speed_start: float = key(300.0, "speed_unit", "first speed of the range", low=0, low_open=True)
    speed_stop: float = key(400.0, "speed_unit", "last speed of the range", low=0, low_open=True)
    speed_count: int = key(21, "-", "number of speeds in the range", low=1, high=10000)
    divergence_amplitude: float = key(0.05, "m", "radial displacement above which a run is "
                                      "stopped and classified divergent", low=0,
                                      low_open=True)
    grid: dict = key({}, "-", "a map over other case keys (a table `[study.grid]` of dotted "
                     "names and lists of values, e.g. `\"contact.friction\" = [0, 0.5]`): "
                     "the speeds are swept at every combination of the values, each run "
                     "cached by content under out/points/ (the study stage; "
                     "docs/studies.md); `modalrub run --set KEY=V1,V2` gives one from the "
                     "command line")
    kick: str = key("single", "-", "'single': each speed's verdict is for the one starting "
                    "kick of [excitation]; 'threshold': each speed also gets the smallest kick "
                    "(pulse reach, in clearances) that makes it interact, bracketed by "
                    "bisection between kick_min and kick_max (summary.json's kick_low and "
                    "kick_high, show, the report; about 2 + log2((kick_max - kick_min) / "
                    "kick_tolerance) more runs per speed); 'ensemble': each speed runs at "
                    "kick_members kicks evenly spaced over the case's scaled by 1 -+ "
                    "kick_spread, and gives the share that interact with its 95% interval "
                    "(summary.json's rub_share, show, the report; the answer that converges "
                    "with the mesh where the single kick's verdict does not, docs/contact.md "
                    "2.8)",
                    choices=("single", "threshold", "ensemble"))
    kick_spread: float = key(0.1, "-", "'ensemble': the largest relative change of the kick "
                             "in the ensemble (0.1: kicks from 0.9 to 1.1 times the case's)",
                             low=0, low_open=True, high=0.9)
    kick_members: int = key(ENSEMBLE_MEMBERS, "-", "'ensemble': how many kicks, odd so that "
                            "the case's own is one (5: the case's and 1 -+ kick_spread, "
                            "1 -+ kick_spread / 2; the standard error of a share near 1/2 is "
                            "0.22 with 5 runs, 0.17 with 9: docs/contact.md 2.8 uses 9)",
                            choices=(3, 5, 7, 9, 11, 13, 15, 17, 19, 21))
    kick_min: float = key(1.0, "-", "lower end of the kick-threshold search, in clearances "
                          "(below 1 the pulse alone does not close the gap)", low=0,
                          low_open=True)
    kick_max: float = key(4.0, "-", "upper end of the kick-threshold search, in clearances",
                          low=0, low_open=True)
    kick_tolerance: float = key(0.125, "-", "width of the kick-threshold bracket, in "
                                "clearances, below which the bisection stops", low=0,
                                low_open=True)
    adaptive: bool = key(False, "-", "a map refines its speed axis only where the motion "
                         "changes: the speeds above are the coarse grid, and every interval "
                         "whose two ends differ in motion is bisected until it is at most "
                         "refine_tolerance wide")
    refine_tolerance: float = key(1.0, "-", "width (in speed_unit: rad/s, rpm, or a fraction "
                                  "of Omega_ct such as 0.01) below which an interval of an "
                                  "adaptive map is not bisected further: less than the widest "
                                  "coarse interval and at least that interval over 2^20",
                                  low=0, low_open=True)


@dataclass(frozen=True)
class Outputs:
    """What the report holds."""

    mode_shapes: bool = key(True, "-", "render the mode shapes with pyvista")
    animations: bool = key(True, "-", "animated GIFs of the travelling waves")
    histories: int = key(3, "-", "how many speeds get time-history plots", low=0)


@dataclass(frozen=True)
class Limits:
    """Where the linear elastic model stops describing the engine (docs/model.md 3.5): the
    yield strengths that each run's peak von Mises stress is held against, and the rotation
    its linear kinematics allow. They judge results and make none: changing them reruns no
    run (the report alone is redrawn), and show and the report apply the values the case has
    now. Table 1 gives only E and rho; the yield strengths' defaults are typical handbook
    values of alloys with those properties: set the engine's own."""

    casing_yield_strength: float = key(345e6, "Pa", "0.2% proof stress of the casing "
                                       "(default: 2024-T3 aluminium alloy, E 70-73 GPa)",
                                       low=0, low_open=True)
    disk_yield_strength: float = key(550e6, "Pa", "0.2% proof stress of the blades (default: "
                                     "a hardened and tempered 12% chromium martensitic "
                                     "stainless blade steel, AISI 410 class)", low=0,
                                     low_open=True)

    max_rotation: float = key(0.1, "rad", "largest rotation of the material that the linear "
                              "kinematics describe (default 0.1 rad: sin and cos are then "
                              "within 0.17% and 0.5% of theta and 1, and the strain's neglected "
                              "theta^2 / 2 is 0.5%, the aluminium's elastic range)", low=0,
                              low_open=True)

    @property
    def yields(self) -> dict[str, float]:
        """The yield strengths by structure, Pa (contact.limits)."""
        return {"casing": self.casing_yield_strength, "disk": self.disk_yield_strength}


@dataclass(frozen=True)
class Calibration:
    """Where the disk's springs ([beam] root_tangential_stiffness, root_rotational_stiffness,
    coupling_stiffness) come from (docs/calibration.md): the critical speeds they were fitted
    to and the geometry they were fitted for. The defaults are the paper's fit, the one the
    default springs come from. `modalrub calibrate` fits the springs to these targets for the
    case's own geometry and writes them with this record; `modalrub show` warns when the
    case's N, blade length or lean is not the one recorded here. No stage reads this section:
    changing it reruns nothing."""

    nodal_diameters: list = key([3.0, 4.0, 5.0], "-", "the nodal diameters k of the targets "
                                "(integers, each at least 2 and below N/2)")
    targets: list = key([301.56, 343.58, 390.37], "rad/s", "the critical speeds Omega_ct = "
                        "(omega_c + omega_bd) / k the springs are fitted to, one per nodal "
                        "diameter (default: the paper's, Legrand et al. 2009, for k = 3, 4, 5; "
                        "docs/model.md 2)")
    n_blades: int = key(22, "-", "the N the springs were fitted for", low=5, high=400)
    blade_length: float = key(0.2, "m", "the blade length the springs were fitted for",
                              low=0, low_open=True)
    lean: float = key(0.2, "-", "the lean the springs were fitted for", low=0, high=1.0)
    curvature: float = key(1.0, "-", "the blade curvature the springs were fitted for "
                           "(recorded; show does not compare it: the paper's studies vary "
                           "the curvature with the same springs, docs/calibration.md)",
                           low=-2.0, high=2.0)


SECTIONS: dict[str, type] = {
    "model": Model,
    "disk": Disk,
    "casing": CasingSection,
    "beam": Beam,
    "fem": Fem,
    "rom": Rom,
    "contact": Contact,
    "excitation": Excitation,
    "time": Time,
    "study": Study,
    "outputs": Outputs,
    "limits": Limits,
    "calibration": Calibration,
}


@dataclass(frozen=True)
class Case:
    """A validated case: its directory and one frozen object per section."""

    path: Path
    model: Model
    disk: Disk
    casing: CasingSection
    beam: Beam
    fem: Fem
    rom: Rom
    contact: Contact
    excitation: Excitation
    time: Time
    study: Study
    outputs: Outputs
    limits: Limits
    calibration: Calibration

    @property
    def directory(self) -> Path:
        return self.path.parent

    @property
    def out(self) -> Path:
        return self.directory / "out"

    @property
    def name(self) -> str:
        return self.directory.name

    def speeds(self, critical_speed: float | None = None) -> tuple[float, ...]:
        """The swept rotation speeds (rad/s).

        With ``study.speed_unit = "critical"`` the case gives fractions of Omega_ct, and
        ``critical_speed`` (rad/s, from the case's modes) is required.
        """
        scale = self.speed_scale(critical_speed)
        return tuple(scale * v for v in self.speed_values())

    def speed_scale(self, critical_speed: float | None = None) -> float:
        """rad/s per unit of ``study.speed_unit``: 1, 2 pi / 60 for rpm, or ``critical_speed``
        (rad/s, required) for fractions of Omega_ct."""
        unit = self.study.speed_unit
        if unit == "critical":
            if critical_speed is None:
                raise ValueError("study.speed_unit = 'critical': the speeds need the case's "
                                 "critical speed (its modes)")
            return float(critical_speed)
        return 2 * math.pi / 60 if unit == "rpm" else 1.0

    def speed_values(self) -> tuple[float, ...]:
        """The sweep as the case file gives it, in ``study.speed_unit``."""
        s = self.study
        if s.speeds:
            return tuple(float(v) for v in s.speeds)
        if s.speed_count == 1:
            return (float(s.speed_start),)
        step = (s.speed_stop - s.speed_start) / (s.speed_count - 1)
        return tuple(float(s.speed_start + i * step) for i in range(s.speed_count))

    def section_digest(self, *names: str) -> str:
        """Content hash of the named sections (what a stage reads).

        ``"study"`` is the speed sweep without the map's keys (:data:`MAP_KEYS`: a grid
        changes no stage but the study); ``"study.grid"`` is those keys alone. ``"rom"`` is
        the basis that is built (:meth:`Rom.built`, without the route keys of 'auto'),
        ``"rom.auto"`` the route keys (:data:`AUTO_KEYS`, the basis as given).
        """
        data = {}
        for n in names:
            if n == "study.grid":
                data[n] = {k: getattr(self.study, k) for k in MAP_KEYS}
                continue
            if n == "rom.auto":
                data[n] = {k: getattr(self.rom, k) for k in AUTO_KEYS}
                continue
            if n == "rom":
                data[n] = self.rom.structure()
                continue
            data[n] = dataclasses.asdict(getattr(self, n))
            if n == "study":
                for k in MAP_KEYS:
                    data[n].pop(k)
        return content_digest(json.dumps(data, sort_keys=True).encode())

    @property
    def grid(self) -> dict[str, tuple]:
        """The study grid, {dotted key: values} in the order given (empty: no map)."""
        return dict(self.study.grid)

    def replace(self, **sections) -> Case:
        return dataclasses.replace(self, **sections)


def dotted_keys() -> list[str]:
    """Every case key as ``section.key``."""
    return [f"{name}.{f.name}" for name, cls in SECTIONS.items() for f in fields(cls)]


def expected(meta: dict, typ) -> str:
    """What a key allows, in words (its type, range or choices)."""
    name = {int: "an integer", float: "a number", str: "a string", bool: "true or false",
            list: "a list of numbers > 0",
            dict: "a table of dotted case keys and non-empty lists of their values"}[typ]
    if meta["choices"] is not None:
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    lo, hi = meta["low"], meta["high"]
    if lo is not None and hi is not None:
        return f"{name} in {'(' if meta['low_open'] else '['}{lo}, {hi}]"
    if lo is not None:
        return f"{name} {'>' if meta['low_open'] else '>='} {lo}"
    return name


def format_value(value) -> str:
    """A key's value as case.toml would spell it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple) and value and all(isinstance(v, tuple) for v in value):  # grid
        return "{" + ", ".join(f'"{k}" = [' + ", ".join(map(format_value, vs)) + "]"
                               for k, vs in value) + "}"
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def format_values(values) -> str:
    """Keys and values (a mapping, or (key, value) pairs) as a case's grid names a
    combination: "contact.friction = 0.5, disk.curvature = 1"."""
    items = values.items() if hasattr(values, "items") else values
    return ", ".join(f"{k} = {format_value(v)}" for k, v in items)
