"""The case format: every key of case.toml with its type, unit, default, range and meaning.

A case file is TOML with the sections below. Each section is a frozen dataclass whose fields
carry their schema in ``metadata`` (see :func:`key`); :func:`load_case` reads a file into a
:class:`Case`, and every problem is a :class:`CaseError` that names the file, the key and what
was expected. ``modalrub schema`` prints this reference; docs/case-format.md is generated from it.

Defaults are the paper's (Legrand et al. 2009, Table 1, docs/model.md section 2) where the paper
gives a value; the rest are ours and say where they come from.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import itertools
import json
import math
import stat
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, get_type_hints

__all__ = ["Case", "CaseError", "MAP_KEYS", "SECTIONS", "check_grid_values", "check_rim_speed",
           "check_run_size", "dotted_keys", "format_value", "grid_points", "load_case",
           "override", "parse_case", "reference_markdown", "with_grid"]


class CaseError(ValueError):
    """A case file that does not follow the schema: one line, file, key and what was expected."""

    def __init__(self, path: str | Path, key: str, message: str):
        self.path, self.key, self.message = str(path), key, message
        where = f"{self.path}: {key}: " if key else f"{self.path}: "
        super().__init__(where + message)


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

    basis: str = key("craig-bampton", "-", "'craig-bampton': the blade-tip and casing "
                     "contact dof kept physical (static constraint modes), plus "
                     "fixed-interface modes below fixed_interface_frequency: the cheapest "
                     "basis whose verdicts match the full-order reference (docs/contact.md); "
                     "'pair': the k-nodal-diameter pair of each structure (the paper's "
                     "model); 'cutoff': every mode below max_frequency; 'family': the modes "
                     "the N blade tips couple to k (the disk's k-family, the casing's "
                     "harmonics k, N - k, N + k, ...) below max_frequency. On the beam "
                     "model all but 'pair' are dense solves of the whole structure; the 2D "
                     "model computes them one nodal diameter at a time on its sector "
                     "(docs/fem.md); model.type = 'beam-full' integrates every mode "
                     "whatever the basis",
                     choices=("craig-bampton", "pair", "cutoff", "family"))
    max_frequency: float = key(1e4, "rad/s", "highest mode kept by 'cutoff' and 'family'",
                               low=0, low_open=True)
    fixed_interface_frequency: float = key(0.0, "rad/s", "highest fixed-interface mode of "
                                           "'craig-bampton' (0: the constraint modes alone, "
                                           "the cheapest basis that agrees with the "
                                           "full-order reference, docs/contact.md)",
                                           low=0.0)
    casing_max_frequency: float = key(4e5, "rad/s", "2D model only: highest casing mode of "
                                      "'craig-bampton' (the continuum ring's contact face is "
                                      "not condensed: its constraint modes reach through the "
                                      "thickness, ~5e6 rad/s; the beam ring's modes end near "
                                      "4e5 rad/s)", low=0, low_open=True)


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
                      choices=("lagrange", "lcp", "penalty"))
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

    step: float = key(0.0, "s", "time step h; 0 derives it from the stability limit: "
                      "h = safety * 2 / omega_max", low=0.0)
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


@dataclass(frozen=True)
class Study:
    """The speed sweep."""

    speed_unit: str = key("rad/s", "-", "unit of speeds, speed_start and speed_stop: 'rad/s', "
                          "or 'critical' for fractions of the analytic critical speed "
                          "Omega_ct = (omega_c + omega_bd) / k of the case's own modes (the "
                          "sweep then follows Omega_ct when the structure changes)",
                          choices=("rad/s", "critical"))
    speeds: list = key([], "rad/s", "explicit list of rotation speeds; overrides the range")
    speed_start: float = key(300.0, "rad/s", "first speed of the range", low=0, low_open=True)
    speed_stop: float = key(400.0, "rad/s", "last speed of the range", low=0, low_open=True)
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
    adaptive: bool = key(False, "-", "a map refines its speed axis only where the motion "
                         "changes: the speeds above are the coarse grid, and every interval "
                         "whose two ends differ in motion is bisected until it is at most "
                         "refine_tolerance wide")
    refine_tolerance: float = key(1.0, "-", "width (in speed_unit: rad/s, or a fraction of "
                                  "Omega_ct such as 0.01) below which an interval of an "
                                  "adaptive map is not bisected further", low=0,
                                  low_open=True)


@dataclass(frozen=True)
class Outputs:
    """What the report holds."""

    mode_shapes: bool = key(True, "-", "render the mode shapes with pyvista")
    animations: bool = key(True, "-", "animated GIFs of the travelling waves")
    histories: int = key(3, "-", "how many speeds get time-history plots", low=0)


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
        s = self.study
        scale = 1.0
        if s.speed_unit == "critical":
            if critical_speed is None:
                raise ValueError("study.speed_unit = 'critical': the speeds need the case's "
                                 "critical speed (its modes)")
            scale = float(critical_speed)
        return tuple(scale * v for v in self.speed_values())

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
        changes no stage but the study); ``"study.grid"`` is those keys alone.
        """
        data = {}
        for n in names:
            if n == "study.grid":
                data[n] = {k: getattr(self.study, k) for k in MAP_KEYS}
                continue
            data[n] = dataclasses.asdict(getattr(self, n))
            if n == "study":
                for k in MAP_KEYS:
                    data[n].pop(k)
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]

    @property
    def grid(self) -> dict[str, tuple]:
        """The study grid, {dotted key: values} in the order given (empty: no map)."""
        return dict(self.study.grid)

    def replace(self, **sections) -> Case:
        return dataclasses.replace(self, **sections)


# Bounds of what a case may ask for (refused up front, with the estimate)
MAX_TIP_SPEED = 2000.0  # m/s rim speed; fan tips run at about 500 m/s
MAX_CRITICAL_FRACTION = 100.0  # study.speed_unit = "critical": speeds up to 100 Omega_ct
WAVE_SPEED_RANGE = (10.0, 1e5)  # m/s, sqrt(E / rho): rubber ~30, steel ~5200, diamond ~18000
MAX_OUTPUT_BYTES = 2 * 1024**3  # outputs one speed keeps in memory
MAX_SWEEP_BYTES = 16 * 1024**3  # result files of a whole sweep
MAX_STEPS = 1e10  # time steps of a whole sweep
STEPS_PER_SECOND = 1.5e5  # the default basis's rate on one core, for the time estimate


def _expected(meta: dict, typ) -> str:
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


def _check_value(path, dotted: str, value: Any, typ, meta: dict):
    if typ is bool:
        ok = isinstance(value, bool)
    elif typ is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif typ is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if ok:
            value = float(value)
            ok = math.isfinite(value)
    elif typ is str:
        ok = isinstance(value, str)
    elif typ is list:
        ok = isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        if ok:
            bad = [v for v in value if not (math.isfinite(v) and v > 0)]
            if bad:
                raise CaseError(path, dotted, f"expected {_expected(meta, typ)}, got {value!r} "
                                f"({format_value(float(bad[0]))} is not a finite number > 0)")
            value = tuple(float(v) for v in value)
    elif typ is dict:
        if not isinstance(value, dict):
            raise CaseError(path, dotted, f"expected {_expected(meta, typ)}, got {value!r}")
        # "contact.friction" = [...] (a quoted key) or contact.friction = [...] (TOML's dotted
        # key: a table contact holding friction): the same grid key
        flat = []
        for k, v in value.items():
            if isinstance(v, dict):
                flat += [(f"{k}.{k2}", v2) for k2, v2 in v.items()]
            else:
                flat.append((k, v))
        keys = [k for k, _ in flat]
        for k in keys:
            if keys.count(k) > 1:
                raise CaseError(path, f'study.grid."{k}"', "given twice (quoted and as a "
                                "dotted key)")
        return tuple((k, check_grid_values(path, k, v)) for k, v in flat)
    else:  # pragma: no cover - schema error
        raise TypeError(typ)
    if ok and meta["choices"] is not None:
        ok = value in meta["choices"]
    if ok and typ in (int, float):
        lo, hi = meta["low"], meta["high"]
        if lo is not None and (value < lo or (meta["low_open"] and value == lo)):
            ok = False
        if hi is not None and value > hi:
            ok = False
    if not ok:
        raise CaseError(path, dotted, f"expected {_expected(meta, typ)}, got {value!r}")
    return value


def _did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _build_section(path, name: str, cls: type, table: Any):
    if not isinstance(table, dict):
        raise CaseError(path, name, "expected a table (a [section])")
    hints = get_type_hints(cls)
    known = {f.name: f for f in fields(cls)}
    for k in table:
        if k not in known:
            raise CaseError(path, f"{name}.{k}", "unknown key" + _did_you_mean(k, known))
    values = {}
    for k, v in table.items():
        values[k] = _check_value(path, f"{name}.{k}", v, hints[k], known[k].metadata)
    return cls(**values)


# the study keys that make a map (not read by the stages of the case's own sweep)
MAP_KEYS = ("grid", "adaptive", "refine_tolerance")
# keys a study grid may not vary: the speed axis and the map itself; the outputs change no result
_NOT_VARIED = {f"study.{k}": "it sets the speed axis of the map (vary the speeds with "
               "study.adaptive)" for k in ("speed_unit", "speeds", "speed_start", "speed_stop",
                                            "speed_count")}
_NOT_VARIED.update({f"study.{k}": "it defines the map itself" for k in MAP_KEYS})
MAX_GRID_POINTS = 10000  # combinations of a study grid's values


def dotted_keys() -> list[str]:
    """Every case key as ``section.key``."""
    return [f"{name}.{f.name}" for name, cls in SECTIONS.items() for f in fields(cls)]


def check_grid_values(path, dotted, values, *, label: str | None = None) -> tuple:
    """The values of one grid key, validated as case.toml values of that key (CaseError
    naming ``label``, by default ``study.grid."KEY"``, and what was expected)."""
    label = label or f'study.grid."{dotted}"'
    known = dotted_keys()
    if not isinstance(dotted, str) or dotted not in known:
        raise CaseError(path, label, "unknown key, expected a dotted name section.key"
                        + _did_you_mean(str(dotted), known))
    if dotted in _NOT_VARIED or dotted.startswith("outputs."):
        raise CaseError(path, label, "cannot be varied in a study: " +
                        _NOT_VARIED.get(dotted, "the outputs change no result"))
    section, name = dotted.split(".")
    cls = SECTIONS[section]
    if not isinstance(values, list | tuple) or not values:
        raise CaseError(path, label, f"expected a non-empty list of values, got {values!r}")
    f = next(f for f in fields(cls) if f.name == name)
    typ = get_type_hints(cls)[name]
    checked = []
    for v in values:
        v = _check_value(path, label, v, typ, f.metadata)
        if v in checked:
            raise CaseError(path, label, f"the value {format_value(v)} is given twice")
        checked.append(v)
    return tuple(checked)


def override(case: Case, values: dict) -> Case:
    """The case with some keys set ({dotted key: value}, values already checked), without a
    study grid: one point of a map. Not checked for consistency (see :func:`grid_points`)."""
    by_section: dict[str, dict] = {}
    for dotted, value in values.items():
        section, name = dotted.split(".")
        by_section.setdefault(section, {})[name] = value
    sections = {s: dataclasses.replace(getattr(case, s), **kv) for s, kv in by_section.items()}
    study = dataclasses.replace(sections.get("study", case.study), grid=())
    return case.replace(**{**sections, "study": study})


def grid_points(case: Case, *, path=None) -> list[tuple[dict, Case]]:
    """Every combination of the study grid's values (the first key varying slowest) with its
    case, each checked like a case file (CaseError naming the combination)."""
    grid = case.grid
    if not grid:
        return []
    count = math.prod(len(v) for v in grid.values())
    where = path if path is not None else case.path
    if count > MAX_GRID_POINTS:
        raise CaseError(where, "study.grid", f"{count} combinations of values (bound "
                        f"{MAX_GRID_POINTS})")
    points = []
    for combo in itertools.product(*grid.values()):
        values = dict(zip(grid, combo, strict=True))
        point = override(case, values)
        try:
            _check_consistency(where, point)
        except CaseError as err:
            at = ", ".join(f"{k} = {format_value(v)}" for k, v in values.items())
            raise CaseError(where, "study.grid", f"at {at}: {err.key}: {err.message}") from None
        points.append((values, point))
    return points


def with_grid(case: Case, grid: dict, *, source: str = "--set") -> Case:
    """The case with grid keys added or replaced ({dotted key: [values]}, e.g. from the
    command line), checked as case.toml would be; errors name ``source`` and the key."""
    checked = {k: check_grid_values(source, k, v, label=k) for k, v in grid.items()}
    merged = {**case.grid, **checked}
    new = case.replace(study=dataclasses.replace(case.study, grid=tuple(merged.items())))
    grid_points(new, path=source)
    return new


def _check_consistency(path, case: Case) -> None:
    d, m = case.disk, case.model
    if d.blade_length >= d.tip_radius:
        raise CaseError(path, "disk.blade_length", f"expected less than disk.tip_radius "
                        f"({d.tip_radius}), got {d.blade_length}")
    if d.hub_radius >= d.tip_radius - d.blade_length:
        raise CaseError(path, "disk.hub_radius", "expected less than the blade root radius "
                        f"(tip_radius - blade_length = {d.tip_radius - d.blade_length:g}), "
                        f"got {d.hub_radius}")
    if not 2 * m.nodal_diameter < d.n_blades:
        raise CaseError(path, "model.nodal_diameter", "expected an integer in "
                        f"[2, {(d.n_blades - 1) // 2}] (below N/2 for N = {d.n_blades}), "
                        f"got {m.nodal_diameter}")
    _check_geometry(path, case)
    _check_materials(path, case)
    if m.casing_max_k < m.nodal_diameter:
        raise CaseError(path, "model.casing_max_k", "expected at least model.nodal_diameter "
                        f"({m.nodal_diameter}), got {m.casing_max_k}")
    s = case.study
    if not s.speeds and s.speed_count > 1 and s.speed_stop <= s.speed_start:
        raise CaseError(path, "study.speed_stop", f"expected more than study.speed_start "
                        f"({s.speed_start}), got {s.speed_stop}")
    if s.grid and s.adaptive:
        coarse = sorted(set(case.speed_values()))
        widest = max((b - a for a, b in zip(coarse, coarse[1:], strict=False)), default=0.0)
        if not s.refine_tolerance < widest:
            raise CaseError(path, "study.refine_tolerance", "expected less than the widest "
                            f"interval of the coarse speeds ({widest:g} {s.speed_unit}) for "
                            f"an adaptive map to refine, got {s.refine_tolerance:g}")
    if s.speed_unit == "critical":
        top = max(case.speed_values())
        if top > MAX_CRITICAL_FRACTION:
            raise CaseError(path, _top_speed_key(case),
                            f"expected fractions of the critical speed of at most "
                            f"{MAX_CRITICAL_FRACTION:g} (study.speed_unit = 'critical'), "
                            f"got {top:g}")
        return  # the speeds, hence the run size, are known once the modes are
    check_rim_speed(path, case, case.speeds())
    check_run_size(path, case)


def _top_speed_key(case: Case) -> str:
    """The key that sets the sweep's highest speed."""
    s = case.study
    if s.speeds:
        return "study.speeds"
    return "study.speed_stop" if s.speed_count > 1 else "study.speed_start"


def check_rim_speed(path, case: Case, speeds) -> None:
    """Refuse speeds (rad/s) whose rim speed Omega R_b exceeds MAX_TIP_SPEED (at load, or once
    the speeds are known when they are fractions of Omega_ct)."""
    top = max(speeds)
    rim = top * case.disk.tip_radius
    if rim > MAX_TIP_SPEED:
        given = (f"{max(case.speed_values()):g} Omega_ct = "
                 if case.study.speed_unit == "critical" else "")
        raise CaseError(path, _top_speed_key(case), "expected a rim speed Omega "
                        f"disk.tip_radius of at most {MAX_TIP_SPEED:g} m/s (no blade survives "
                        f"more), got {given}{top:g} rad/s ({rim:.3g} m/s)")


# the linked disk's keys (2D model only): all zero, or all positive
LINKED_KEYS = ("shank_thickness", "shank_spacing", "platform_thickness", "platform_width",
               "link_thickness", "link_radius")


def _check_geometry(path, case: Case) -> None:
    """The blade tips inside the casing's inner face, with a gap at rest they can hold."""
    d, c = case.disk, case.casing
    inner = c.radius - c.thickness / 2
    if c.thickness >= c.radius:
        raise CaseError(path, "casing.thickness", f"expected less than casing.radius "
                        f"({c.radius}), got {c.thickness}")
    if d.tip_radius >= inner:
        raise CaseError(path, "disk.tip_radius", "expected less than the casing's inner "
                        f"radius (casing.radius - casing.thickness / 2 = {inner:g} m), got "
                        f"{d.tip_radius}")
    root = d.tip_radius - d.blade_length
    linked = {name: getattr(d, name) for name in LINKED_KEYS}
    if any(linked.values()):
        for name, value in linked.items():
            if value <= 0:
                raise CaseError(path, f"disk.{name}", "expected a value > 0 (the linked disk "
                                f"needs all of {', '.join(LINKED_KEYS)}, the solid annulus "
                                f"none of them), got {value}")
        lo, hi = d.link_radius - d.link_thickness / 2, d.link_radius + d.link_thickness / 2
        top = root - d.platform_thickness
        if not d.hub_radius < lo < hi < top:
            raise CaseError(path, "disk.link_radius", "expected the links (link_radius +- "
                            f"link_thickness / 2 = {lo:g} .. {hi:g} m) between "
                            f"disk.hub_radius ({d.hub_radius:g} m) and the platforms' "
                            f"underside (root radius - platform_thickness = {top:g} m)")
    if case.contact.clearance >= c.radius - root:
        raise CaseError(path, "contact.clearance", "expected less than casing.radius - "
                        f"(disk.tip_radius - disk.blade_length) = {c.radius - root:g} m (the "
                        "tips at rest, at casing.radius - clearance, lie beyond the blade "
                        f"roots), got {case.contact.clearance}")


def _check_materials(path, case: Case) -> None:
    """Wave speeds of a solid (in-range moduli and densities whose ratio is not)."""
    for name in ("disk", "casing"):
        sec = getattr(case, name)
        speed = math.sqrt(sec.young / sec.density)
        lo, hi = WAVE_SPEED_RANGE
        if not lo <= speed <= hi:
            raise CaseError(path, f"{name}.young", f"expected a wave speed sqrt(young / "
                            f"density) in [{lo:g}, {hi:g}] m/s (a solid's), got "
                            f"{speed:.3g} m/s from {name}.young = {sec.young:g} and "
                            f"{name}.density = {sec.density:g}")


def _duration(case: Case, speed: float) -> float:
    t = case.time
    return t.duration if t.duration > 0 else t.revolutions * 2 * math.pi / speed


def check_run_size(path, case: Case, steps: list[float] | None = None,
                   speeds: list[float] | None = None) -> dict:
    """Refuse a sweep whose outputs, time steps or files are absurd, with the estimate.

    ``steps`` are the time steps (s) of the speeds; without them (the case file alone: the
    step derives from the modes) they hold for the longest step a run can take,
    h <= 2 pi / (N Omega steps_per_passage), so that a refusal is certain. ``speeds`` (rad/s)
    default to the case's (required when they are fractions of Omega_ct). Returns the
    estimate (``steps``, ``output_bytes`` per speed in memory, ``disk_bytes`` of the sweep).
    """
    t, n = case.time, case.disk.n_blades
    speeds = case.speeds() if speeds is None else speeds
    per_step, total_steps, disk, worst = [], 0.0, 0.0, (0.0, None, 0.0)
    for i, w in enumerate(speeds):
        duration = _duration(case, w)
        if steps is not None:
            h = steps[i]
        elif t.step > 0:
            h = t.step
        else:  # a lower bound on the number of steps: the passage bound of contact.plan.time_step
            h = 2 * math.pi / (n * w * t.steps_per_passage)
        count = duration / h
        samples = min(duration * t.output_rate, count) + 2
        memory = samples * (2 * n + 7) * 8  # time, q, amplitude, gap, force (float64)
        disk += samples * (2 * n * 4 + 7 * 8)  # gap and force stored as float32
        total_steps += count
        per_step.append(count)
        if memory > worst[0]:
            worst = (memory, w, duration)
    which = "time.duration" if t.duration > 0 else "time.revolutions"
    if worst[0] > MAX_OUTPUT_BYTES:
        raise CaseError(path, which, f"the run at {worst[1]:g} rad/s lasts {worst[2]:.3g} s "
                        f"and would keep {_bytes(worst[0])} of outputs (bound "
                        f"{_bytes(MAX_OUTPUT_BYTES)} per speed); lower {which} or "
                        "time.output_rate")
    if total_steps > MAX_STEPS:
        single = max(per_step) > MAX_STEPS / 10
        key_ = ("time.step" if t.step > 0 else which) if single else \
            ("study.speeds" if case.study.speeds else "study.speed_count")
        raise CaseError(path, key_, f"the sweep would take {total_steps:.3g} time steps "
                        f"({len(speeds)} speeds, about {_hours(total_steps)} at "
                        f"{STEPS_PER_SECOND:.2g} steps/s; bound {MAX_STEPS:.0e}); change "
                        f"{key_}" + ("" if t.step == 0 or key_ == "time.step" else
                                     " or raise time.step"))
    if disk > MAX_SWEEP_BYTES:
        raise CaseError(path, "study.speed_count" if not case.study.speeds else "study.speeds",
                        f"the sweep would write {_bytes(disk)} of results (bound "
                        f"{_bytes(MAX_SWEEP_BYTES)}); fewer speeds, or lower {which} or "
                        "time.output_rate")
    return {"steps": per_step, "output_bytes": worst[0], "disk_bytes": disk}


def _bytes(n: float) -> str:
    if not math.isfinite(n):
        return "more than 1e308 B"
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024


def _hours(steps: float) -> str:
    hours = steps / STEPS_PER_SECOND / 3600
    return f"{hours:.3g} h" if hours < 24 * 365 else f"{hours / 24 / 365:.3g} years"


def parse_case(text: str, path: str | Path = "case.toml") -> Case:
    """Validate the TOML text of a case file. Raises :class:`CaseError`."""
    path = Path(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(path, "", f"not valid TOML: {err}") from None
    for name in raw:
        if name not in SECTIONS:
            raise CaseError(path, name, "unknown section" + _did_you_mean(name, SECTIONS))
    sections = {name: _build_section(path, name, cls, raw.get(name, {}))
                for name, cls in SECTIONS.items()}
    case = Case(path=path.resolve(), **sections)
    _check_consistency(path, case)
    grid_points(case, path=path)
    return case


MAX_CASE_FILE = 1 << 20  # bytes; a case file is a page of TOML


def load_case(path: str | Path) -> Case:
    """Read and validate a case: a case.toml file or a directory holding one.

    The file must be a regular file named case.toml (its directory is the case, and out/
    beside it is the case's), at most a MiB; a device or a FIFO is refused before it is
    opened.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "case.toml"
    try:
        info = path.stat()
    except FileNotFoundError:
        raise CaseError(path, "", "no such case file") from None
    except OSError as err:
        raise CaseError(path, "", f"cannot read: {err.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise CaseError(path, "", "not a regular file (a case is a directory holding "
                        "case.toml)")
    if path.name != "case.toml":
        raise CaseError(path, "", "expected a file named case.toml (a case is a directory "
                        "holding case.toml; its results go to out/ beside it)")
    if info.st_size > MAX_CASE_FILE:
        raise CaseError(path, "", f"{info.st_size} bytes: too large for a case file (at most "
                        f"{MAX_CASE_FILE})")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError(path, "", "no such case file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(path, "", f"cannot read: {err}") from None
    return parse_case(text, path)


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


def reference_markdown() -> str:
    """The case-format reference (docs/case-format.md is this text)."""
    lines = ["# The case format", "",
             "Generated by `modalrub schema`; do not edit (the source is "
             "`modalrub/schema.py`).", "",
             "A case is a directory holding `case.toml`; every key is optional and has the "
             "default below. Unknown keys, wrong types and out-of-range values are errors "
             "that name the file and the key.", ""]
    for name, cls in SECTIONS.items():
        hints = get_type_hints(cls)
        lines += [f"## [{name}]", "", (cls.__doc__ or "").strip(), "",
                  "| key | type | unit | default | allowed | meaning |",
                  "|---|---|---|---|---|---|"]
        for f in fields(cls):
            meta, typ = f.metadata, hints[f.name]
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            allowed = _expected(meta, typ)
            kind = "table" if typ is dict else typ.__name__
            shown = "{}" if typ is dict and not default else format_value(default)
            lines.append(f"| `{f.name}` | {kind} | {meta['unit']} | "
                         f"`{shown}` | {allowed} | {meta['doc']} |")
        lines.append("")
    return "\n".join(lines)
