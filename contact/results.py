"""The simulate stage's sweep records and the API that reads them (out/sim/).

Layout of a case's ``out/sim/``:

- ``speed-000.npz``, ``speed-001.npz``, ...: one :class:`~contact.encoding.SimulationResult`
  per swept speed, in the order of the sweep (its arrays, units and file format:
  :mod:`contact.encoding`);
- ``sweep.npz``: the :class:`SweepResult` (one row per speed, and the file names).

Reading::

    from contact import read_sweep
    sweep = read_sweep("cases/paper-n22-k4/out")      # the case's out/ or its out/sim/
    sweep.omega, sweep.motion, sweep.critical_speed_numerical
    run = sweep.simulation(3)                          # a SimulationResult, read on demand
    run.time, run.q, run.gap, run.normal_force, run.tangential_force

A run's line of a sweep or a map is a :class:`Row` (summary.json, ``show``, the CSV, the
study's records); :func:`kick_bracket`, :func:`ensemble_count` and :func:`verdict_source` put
a row's kick threshold, its kick ensemble and a sweep's verdicts in words.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from contact.classify import blade_harmonics, pattern
from contact.encoding import (
    MOTIONS,
    RESULT_FORMAT_VERSION,
    SimulationResult,
    read_simulation,
    readable_version,
    write_zip,
)
from contact.limits import LIMIT_FIELDS
from rom.files import DamagedFileError, read_npz

__all__ = ["RESUME_FILE", "Row", "SweepResult", "ensemble_count", "kick_bracket", "read_sweep",
           "share_interval", "simulation_filename", "verdict_source", "write_sweep"]

CONFIDENCES = ("high", "low")


def simulation_filename(index: int) -> str:
    """The file name of the index-th speed of a sweep."""
    return f"speed-{index:03d}.npz"


def _maybe(value) -> float | None:
    """A float, or None for a missing or NaN one."""
    return None if value is None or math.isnan(float(value)) else float(value)


def kick_bracket(low, high) -> str:
    """A kick-threshold bracket in words, in clearances (Row.kick_low, kick_high; None or NaN
    where not searched or not found)."""
    low, high = _maybe(low), _maybe(high)
    if low is None and high is None:
        return "-"
    if high is None:
        return f"none up to {low:g}"
    if low is None:
        return f"at most {high:g}"
    return f"{low:g} to {high:g}"


def share_interval(count: int, members: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval (95% for the default ``z``) of a share ``count`` of
    ``members`` runs: (p + z^2 / 2n -+ z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n),
    within [0, 1] and never empty, unlike p -+ z sqrt(p (1 - p) / n) at 0 or n of n."""
    n = members
    p = count / n
    mid, half = p + z * z / (2 * n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low, high = (mid - half) / (1 + z * z / n), (mid + half) / (1 + z * z / n)
    # the ends exactly where the formula reaches them (0 of n, n of n), not to round-off
    return (0.0 if count == 0 else max(0.0, low)), (1.0 if count == n else min(1.0, high))


def ensemble_count(share, members) -> str:
    """The kick ensemble's outcome in words with the share's 95% interval,
    "3 of 5 (0.23-0.88)" (Row.rub_share, rub_members; :func:`share_interval`; "-" where not
    run)."""
    members = int(members or 0)
    if members <= 0:
        return "-"
    count = round(float(share) * members)
    low, high = share_interval(count, members)
    return f"{count} of {members} ({low:.2f}-{high:.2f})"


RESUME_FILE = ".finished.json"
"""The record of a sweep's finished speeds in its directory (contact.sweep.run_sweep's
resume: each speed's key, its file's digest, its row)."""


def verdict_source(v: dict, n: int) -> str:
    """Which model gave a sweep's ``n`` verdicts and which checked them, in a sentence, from
    its record (``SweepResult.info["verdicts"]``, contact.checked; ``route`` "checked",
    "direct" or "unchecked", a record without it is "checked")."""
    route = v.get("route", "checked")
    if route == "unchecked":
        return f"{v['cheap']} alone, unchecked: {v['reason']}"
    ratio, limit = v.get("step_ratio"), v.get("direct_ratio")
    why = "" if ratio is None else f" (the full order needs {ratio:.3g} times its steps" + (
        ")" if limit is None else f", at most rom.auto_direct_ratio = {limit:g})"
        if route == "direct" else f", more than rom.auto_direct_ratio = {limit:g})")
    if route == "direct":
        return (f"the {v['reference']} at every speed, rom.basis = \"auto\" having found that "
                f"checking {v['cheap']} would cost about as much{why}")
    tail = (f"more than rom.auto_tolerance = {v['tolerance']}: every verdict is the full "
            "order's" if v["escalated"] else f"rom.auto_tolerance = {v['tolerance']}: the "
            "checked speeds' verdicts are the full order's, the others the basis's")
    return (f"{v['cheap']}, checked against the {v['reference']} at {v['checked']} of {n} "
            f"speeds{why}: {v['disagreed']} disagreed on damped against interacting ({tail})")


@dataclass(frozen=True)
class Row:
    """One run's line of a sweep or a map: what summary.json, ``show``, the CSV and the study
    read of a run (SI units).

    omega : rad/s; motion : one of MOTIONS; max_amplitude_casing, max_amplitude_disk : m,
    the largest radial displacement of the casing (at its interface points) and of the blade
    tips over the run; contact_fraction : fraction of the time steps with a blade in contact;
    growth_rate : 1/s, the fitted growth rate of the amplitude envelope over the run's tail;
    step : s, the time step; tail_amplitude : m, the largest radial amplitude over the tail;
    confidence : "high", or "low" for a verdict near a rule's threshold (contact.classify);
    reason : why it is low ("" where high); solver_failures : contact steps whose solver
    failed (contact.kernel.STAT_NAMES); revolutions : rev, the run's length as integrated
    (contact.sweep.settle: a run goes on until its class settles, or stops at divergence);
    kick_low, kick_high : clearances, the bracket of the speed's kick threshold
    (contact.sweep.kick_threshold: the largest kick found damped, the smallest found
    interacting; None where not searched or not found); gap_harmonic : the blade harmonic
    (nodal diameter round the disk, 1 .. N/2) that holds most of the tail's gap variation
    (contact.classify.blade_harmonics), gap_pattern, force_pattern : the leading harmonics
    of the tail's gaps and contact forces with their shares ("2 (86%), 4 (9%)"; the forces'
    h = 0 is the rub shared by every blade alike; "" without contact in the tail); None in
    records written before they were ("" and no harmonic from a sweep.npz written before);
    rub_share, rub_members : the share of the kick ensemble's runs that interact and their
    number (study.kick = "ensemble", contact.sweep.KickEnsemble; None where not run);
    max_stress_casing, max_stress_disk : Pa, the largest von Mises stress of the casing and of
    the disk over the run's outputs (the beam model: the outer fibres of the ring nodes and
    of the blade roots; the 2D model: the boundary vertices; contact.limits), and
    max_stress_casing_at, max_stress_disk_at : deg, where (the point's angle: fixed frame for
    the casing, rotating frame for the disk), max_stress_casing_radius,
    max_stress_disk_radius : m, its radius; tail_stress_casing, tail_stress_disk : Pa, the
    largest over the run's tail (the rubbing motion's, where the peak is mostly the starting
    pulse's); max_rotation_casing, max_rotation_casing_at, max_rotation_disk,
    max_rotation_disk_at, tail_rotation_casing, tail_rotation_disk : rad and deg, the same
    for the rotation of the material (the beam sections', the 2D model's infinitesimal
    rotation); None in records written before; energy_pattern, family_pattern : the leading
    groups of the tail's modal energy by structure and nodal diameter, and by family
    ("casing ND 2 (61%), casing ND 4 (20%)"; contact.energy), tail_energy_nd : J, the
    tail's mean modal energy of the casing and of the disk by nodal diameter ([casing,
    disk], each by diameter 0 .. D); None in records written before.
    """

    omega: float
    motion: str
    max_amplitude_casing: float
    max_amplitude_disk: float
    contact_fraction: float
    growth_rate: float
    step: float
    tail_amplitude: float
    confidence: str
    reason: str
    solver_failures: int
    revolutions: float
    kick_low: float | None = None
    kick_high: float | None = None
    gap_harmonic: int | None = None
    gap_pattern: str | None = None
    force_pattern: str | None = None
    rub_share: float | None = None
    rub_members: int | None = None
    max_stress_casing: float | None = None
    max_stress_casing_at: float | None = None
    max_stress_casing_radius: float | None = None
    max_stress_disk: float | None = None
    max_stress_disk_at: float | None = None
    max_stress_disk_radius: float | None = None
    tail_stress_casing: float | None = None
    tail_stress_disk: float | None = None
    max_rotation_casing: float | None = None
    max_rotation_casing_at: float | None = None
    max_rotation_disk: float | None = None
    max_rotation_disk_at: float | None = None
    tail_rotation_casing: float | None = None
    tail_rotation_disk: float | None = None
    energy_pattern: str | None = None
    family_pattern: str | None = None
    tail_energy_nd: tuple | None = None

    LIMITS = LIMIT_FIELDS
    # the patterns in words ("" where none, or not recorded, in a sweep.npz)
    PATTERNS = ("gap_pattern", "force_pattern", "energy_pattern", "family_pattern")
    # the fields summary.json's "sweep" rows hold, in their order
    SUMMARY = ("omega", "motion", "max_amplitude_casing", "max_amplitude_disk",
               "tail_amplitude", "growth_rate", "contact_fraction", "confidence", "reason",
               "solver_failures", "revolutions", "gap_harmonic", *PATTERNS, *LIMITS,
               "tail_energy_nd")

    def __post_init__(self):
        if self.motion not in MOTIONS or self.confidence not in CONFIDENCES:
            raise ValueError(f"Row: motion {self.motion!r} or confidence "
                             f"{self.confidence!r} unknown")

    @classmethod
    def of(cls, result: SimulationResult) -> Row:
        """The row of one run."""
        s = result.stats
        gaps = blade_harmonics(result.gap, mean=False)
        forces = blade_harmonics(result.normal_force)
        rubs = bool(forces.any())
        return cls(omega=float(result.omega), motion=result.motion,
                   max_amplitude_casing=float(s["max_amplitude_casing"]),
                   max_amplitude_disk=float(s["max_amplitude_disk"]),
                   contact_fraction=float(s["contact_fraction"]),
                   growth_rate=float(s["growth_rate"]), step=float(result.step),
                   tail_amplitude=float(s["tail_amplitude"]), confidence=s["confidence"],
                   reason=s["confidence_reason"], solver_failures=int(s["solver_failures"]),
                   revolutions=float(s["revolutions"]),
                   kick_low=_maybe(s.get("kick_low")), kick_high=_maybe(s.get("kick_high")),
                   gap_harmonic=int(np.argmax(gaps)) if gaps.any() else None,
                   gap_pattern=pattern(gaps) if rubs else "",
                   force_pattern=pattern(forces) if rubs else "",
                   rub_share=_maybe(s.get("rub_share")),
                   rub_members=None if s.get("rub_members") is None else
                   int(s["rub_members"]),
                   **{name: _maybe(s.get(name)) for name in cls.LIMITS},
                   energy_pattern=s.get("energy_pattern"),
                   family_pattern=s.get("family_pattern"),
                   tail_energy_nd=None if s.get("tail_energy_nd") is None else
                   _table(s["tail_energy_nd"]))

    def as_dict(self) -> dict:
        """Every field, as JSON values."""
        out = {f: getattr(self, f) for f in self.__dataclass_fields__}
        if self.tail_energy_nd is not None:
            out["tail_energy_nd"] = [list(part) for part in self.tail_energy_nd]
        return out

    def summary(self) -> dict:
        """The summary.json "sweep" row (:attr:`SUMMARY`, and the kick threshold's bracket
        where it was searched)."""
        every = self.as_dict()
        row = {f: every[f] for f in self.SUMMARY}
        if self.kick_low is not None or self.kick_high is not None:
            row.update(kick_low=self.kick_low, kick_high=self.kick_high)
        if self.rub_share is not None:
            row.update(rub_share=self.rub_share, rub_members=self.rub_members)
        return row

    @classmethod
    def from_dict(cls, data, where: str = "row") -> Row:
        """A row read back (a study point's record): ValueError naming ``where`` and the first
        missing or mistyped field."""
        if not isinstance(data, dict):
            raise ValueError(f"{where}: not a JSON object")
        values = {}
        for name, f in cls.__dataclass_fields__.items():
            optional = f.type.endswith("| None")
            if name not in data:
                if optional:
                    continue
                raise ValueError(f"{where}: no {name!r}")
            v = data[name]
            if optional and v is None:
                values[name] = None
                continue
            if f.type.startswith("tuple"):  # tail_energy_nd: two lists of numbers
                if not (isinstance(v, list) and len(v) == 2 and all(
                        isinstance(p, list) and all(isinstance(x, int | float) and
                                                    not isinstance(x, bool) for x in p)
                        for p in v)):
                    raise ValueError(f"{where}: {name!r} is {v!r}, expected two lists of "
                                     "numbers")
                values[name] = _table(v)
                continue
            kind = {"float": float, "int": int, "str": str}[f.type.split(" |")[0]]
            ok = isinstance(v, str) if kind is str else \
                isinstance(v, int | float) and not isinstance(v, bool) and \
                (kind is float or float(v).is_integer())
            if not ok:
                raise ValueError(f"{where}: {name!r} is {v!r}, expected {f.type}")
            values[name] = kind(v)
        return cls(**values)


@dataclass(frozen=True)
class SweepResult:
    """A speed sweep: one row per speed, in the sweep's order.

    Parameters
    ----------
    directory : the out/sim/ folder the files live in.
    omega : (s,) rad/s.
    motion : (s,) motion names.
    max_amplitude_casing, max_amplitude_disk : (s,) m, largest radial displacement of the
        casing (at its interface points) and of the blade tips over each run.
    contact_fraction : (s,) fraction of the time steps with at least one blade in contact.
    growth_rate : (s,) 1/s, fitted growth rate of the amplitude envelope over the run's last
        part (negative: decaying).
    files : (s,) file names of the runs in ``directory``.
    critical_speed_numerical : the lowest swept speed whose motion is not damped, or None.
    tail_amplitude : (s,) m, largest radial amplitude over each run's tail (the motion's
        level, where the maximum is the one the starting pulse sets).
    confidence : (s,) "high", or "low" for a verdict near a rule's threshold (contact.classify).
    reason : (s,) why a verdict's confidence is low ("" where it is high).
    info : method, model, basis, step, friction, ... of the sweep.
    solver_failures : (s,) contact steps of each run whose solver failed (iteration cap hit
        or singular system; contact.kernel.STAT_NAMES): a run with any is not a solution of
        its contact problem there, and its verdict's confidence is low. Zeros by default
        (files written before it was recorded).
    revolutions : (s,) rev, each run's length as integrated (contact.sweep.settle); NaN by
        default (files written before it was recorded).
    kick_low, kick_high : (s,) clearances, each speed's kick-threshold bracket (Row); NaN
        where not searched or not found.
    rub_share, rub_members : (s,) the kick ensemble's share that interacts and its size (Row;
        NaN and 0 where not run).
    max_stress_casing, ..., tail_rotation_disk : (s,) the linear range's fields
    (contact.limits.LIMIT_FIELDS: Pa, deg, m, rad; Row); NaN where not computed.
    gap_harmonic : (s,) the tail gaps' leading blade harmonic (Row; -1 where none or not
        recorded); gap_pattern, force_pattern, energy_pattern, family_pattern : (s,) the
        leading harmonics and modal-energy groups in words (Row; "" where none or not
        recorded).
    tail_energy_nd : (s, 2, D + 1) J, the tail's modal energy of the casing and the disk by
        nodal diameter (Row; NaN where not recorded).
    """

    directory: Path
    omega: np.ndarray
    motion: tuple
    max_amplitude_casing: np.ndarray
    max_amplitude_disk: np.ndarray
    contact_fraction: np.ndarray
    growth_rate: np.ndarray
    files: tuple
    critical_speed_numerical: float | None
    tail_amplitude: np.ndarray
    confidence: tuple
    reason: tuple
    info: dict = field(default_factory=dict)
    solver_failures: np.ndarray | None = None
    revolutions: np.ndarray | None = None
    kick_low: np.ndarray | None = None
    kick_high: np.ndarray | None = None
    gap_harmonic: np.ndarray | None = None
    gap_pattern: tuple | None = None
    force_pattern: tuple | None = None
    energy_pattern: tuple | None = None
    family_pattern: tuple | None = None
    tail_energy_nd: np.ndarray | None = None
    rub_share: np.ndarray | None = None
    rub_members: np.ndarray | None = None
    max_stress_casing: np.ndarray | None = None
    max_stress_casing_at: np.ndarray | None = None
    max_stress_casing_radius: np.ndarray | None = None
    max_stress_disk: np.ndarray | None = None
    max_stress_disk_at: np.ndarray | None = None
    max_stress_disk_radius: np.ndarray | None = None
    tail_stress_casing: np.ndarray | None = None
    tail_stress_disk: np.ndarray | None = None
    max_rotation_casing: np.ndarray | None = None
    max_rotation_casing_at: np.ndarray | None = None
    max_rotation_disk: np.ndarray | None = None
    max_rotation_disk_at: np.ndarray | None = None
    tail_rotation_casing: np.ndarray | None = None
    tail_rotation_disk: np.ndarray | None = None

    def __post_init__(self):
        s = self.omega.shape[0]
        if self.rub_members is None:
            object.__setattr__(self, "rub_members", np.zeros(s, dtype=np.int64))
        if self.gap_harmonic is None:
            object.__setattr__(self, "gap_harmonic", np.full(s, -1, dtype=np.int64))
        for name in Row.PATTERNS:
            if getattr(self, name) is None:
                object.__setattr__(self, name, ("",) * s)
        if self.tail_energy_nd is None:
            object.__setattr__(self, "tail_energy_nd", np.full((s, 2, 1), np.nan))
        if self.tail_energy_nd.ndim != 3 or self.tail_energy_nd.shape[:2] != (s, 2):
            raise ValueError(f"SweepResult: tail_energy_nd must be ({s}, 2, D + 1)")
        if self.solver_failures is None:
            object.__setattr__(self, "solver_failures", np.zeros(s, dtype=np.int64))
        for name in ("revolutions", "kick_low", "kick_high", "rub_share", *Row.LIMITS):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(s, np.nan))
        for name in ("max_amplitude_casing", "max_amplitude_disk", "contact_fraction",
                     "growth_rate", "tail_amplitude", "solver_failures", "revolutions",
                     "kick_low", "kick_high", "gap_harmonic", "rub_share", "rub_members",
                     *Row.LIMITS):
            if getattr(self, name).shape != (s,):
                raise ValueError(f"SweepResult: {name} must be ({s},)")
        if not len(self.motion) == len(self.files) == len(self.confidence) == \
                len(self.reason) == s or any(len(getattr(self, n)) != s for n in Row.PATTERNS):
            raise ValueError("SweepResult: one motion, confidence, reason and file per speed")
        if any(m not in MOTIONS for m in self.motion):
            raise ValueError(f"SweepResult: unknown motion in {self.motion}")

    def __len__(self) -> int:
        return self.omega.shape[0]

    def simulation(self, index: int) -> SimulationResult:
        """The index-th run, read from its file; DamagedFileError naming it when it is not the
        run of this sweep's row (another speed, friction, contact method, model or step: a
        folder holding the files of two runs, such as one interrupted over an earlier one)."""
        path = self.directory / self.files[index]
        r = read_simulation(path)
        steps = self.info.get("steps")
        mine = {"omega": float(self.omega[index]), "friction": self.info.get("friction"),
                "method": self.info.get("method"), "model": self.info.get("model"),
                "step": float(steps[index]) if steps and len(steps) > index and
                steps[index] is not None and math.isfinite(steps[index]) else None}
        theirs = {"omega": r.omega, "friction": r.friction, "method": r.method,
                  "model": r.model, "step": r.step}
        differ = [k for k, v in mine.items() if v is not None and theirs[k] != v]
        if differ:
            raise DamagedFileError(
                f"{path}: not the run of this sweep (" + ", ".join(
                    f"{k} {theirs[k]} against the sweep's {mine[k]}" for k in differ) +
                f"): {self.directory} holds the files of two runs (one interrupted over "
                "another?); rerunning the sweep replaces them")
        return r

    @classmethod
    def from_rows(cls, directory: str | Path, rows: list[Row], files, info: dict) -> SweepResult:
        """The sweep of ``rows`` (one per file of ``files``, in the sweep's order)."""
        col = lambda name: np.array([getattr(r, name) for r in rows], dtype=float)  # noqa: E731
        omega = [r.omega for r in rows]
        motion = tuple(r.motion for r in rows)
        hits = [w for w, m in zip(omega, motion, strict=True) if m != "damped"]
        return cls(directory=Path(directory), omega=np.array(omega), motion=motion,
                   max_amplitude_casing=col("max_amplitude_casing"),
                   max_amplitude_disk=col("max_amplitude_disk"),
                   contact_fraction=col("contact_fraction"), growth_rate=col("growth_rate"),
                   files=tuple(files), critical_speed_numerical=min(hits) if hits else None,
                   info=info, tail_amplitude=col("tail_amplitude"),
                   confidence=tuple(r.confidence for r in rows),
                   reason=tuple(r.reason for r in rows),
                   solver_failures=np.array([r.solver_failures for r in rows],
                                            dtype=np.int64),
                   revolutions=col("revolutions"),
                   kick_low=np.array([np.nan if r.kick_low is None else r.kick_low
                                      for r in rows]),
                   kick_high=np.array([np.nan if r.kick_high is None else r.kick_high
                                       for r in rows]),
                   gap_harmonic=np.array([-1 if r.gap_harmonic is None else r.gap_harmonic
                                          for r in rows], dtype=np.int64),
                   **{name: tuple(getattr(r, name) or "" for r in rows)
                      for name in Row.PATTERNS},
                   tail_energy_nd=_energy_table([r.tail_energy_nd for r in rows]),
                   rub_share=np.array([np.nan if r.rub_share is None else r.rub_share
                                       for r in rows]),
                   rub_members=np.array([r.rub_members or 0 for r in rows],
                                        dtype=np.int64),
                   **{name: np.array([np.nan if getattr(r, name) is None else getattr(r, name)
                                      for r in rows], dtype=float) for name in Row.LIMITS})

    def rows(self) -> list[Row]:
        """One :class:`Row` per speed; the step of each is in ``info["steps"]``."""
        steps = self.info.get("steps") or [float("nan")] * len(self)
        return [Row(omega=float(self.omega[i]), motion=self.motion[i],
                    max_amplitude_casing=float(self.max_amplitude_casing[i]),
                    max_amplitude_disk=float(self.max_amplitude_disk[i]),
                    contact_fraction=float(self.contact_fraction[i]),
                    growth_rate=float(self.growth_rate[i]), step=float(steps[i]),
                    tail_amplitude=float(self.tail_amplitude[i]),
                    confidence=self.confidence[i], reason=self.reason[i],
                    solver_failures=int(self.solver_failures[i]),
                    revolutions=float(self.revolutions[i]),
                    kick_low=_maybe(self.kick_low[i]), kick_high=_maybe(self.kick_high[i]),
                    gap_harmonic=None if self.gap_harmonic[i] < 0 else
                    int(self.gap_harmonic[i]),
                    **{name: getattr(self, name)[i] for name in Row.PATTERNS},
                    tail_energy_nd=None if np.isnan(self.tail_energy_nd[i]).all() else
                    _table(self.tail_energy_nd[i]),
                    rub_share=_maybe(self.rub_share[i]),
                    rub_members=int(self.rub_members[i]) if self.rub_members[i] > 0 else None,
                    **{name: _maybe(getattr(self, name)[i]) for name in Row.LIMITS})
                for i in range(len(self))]


def _table(parts) -> tuple:
    """A row's tail_energy_nd as floats: ([casing by diameter], [disk by diameter])."""
    return tuple(tuple(float(v) for v in part) for part in parts)


def _energy_table(parts) -> np.ndarray:
    """(s, 2, D + 1) the rows' tail_energy_nd: zero beyond a row's own diameters (a model
    with fewer: no energy there), NaN for a row without a table."""
    top = max((len(p[j]) for p in parts if p is not None for j in range(2)), default=1)
    out = np.full((len(parts), 2, top), np.nan)
    for i, p in enumerate(parts):
        if p is not None:
            out[i] = 0.0
            for j in range(2):
                out[i, j, :len(p[j])] = p[j]
    return out


def write_sweep(path: str | Path, sweep: SweepResult) -> None:
    """Write sweep.npz atomically (its arrays as in version 2, the members compressed)."""
    crit = sweep.critical_speed_numerical
    data = {"omega": sweep.omega,
            "motion": np.array(sweep.motion, dtype=str),
            "max_amplitude_casing": sweep.max_amplitude_casing,
            "max_amplitude_disk": sweep.max_amplitude_disk,
            "contact_fraction": sweep.contact_fraction, "growth_rate": sweep.growth_rate,
            "tail_amplitude": sweep.tail_amplitude,
            "confidence": np.array(sweep.confidence, dtype=str),
            "reason": np.array(sweep.reason, dtype=str),
            "solver_failures": np.asarray(sweep.solver_failures, dtype=np.int64),
            "revolutions": np.asarray(sweep.revolutions, dtype=float),
            "kick_low": np.asarray(sweep.kick_low, dtype=float),
            "kick_high": np.asarray(sweep.kick_high, dtype=float),
            "gap_harmonic": np.asarray(sweep.gap_harmonic, dtype=np.int64),
            **{name: np.array(getattr(sweep, name), dtype=str) for name in Row.PATTERNS},
            "tail_energy_nd": np.asarray(sweep.tail_energy_nd, dtype=float),
            "rub_share": np.asarray(sweep.rub_share, dtype=float),
            "rub_members": np.asarray(sweep.rub_members, dtype=np.int64),
            **{name: np.asarray(getattr(sweep, name), dtype=float) for name in Row.LIMITS},
            "files": np.array(sweep.files, dtype=str),
            "critical_speed_numerical": np.array(np.nan if crit is None else crit),
            "info": np.array(json.dumps(sweep.info))}
    write_zip(path, data, version=RESULT_FORMAT_VERSION)


def read_sweep(out_dir: str | Path) -> SweepResult:
    """Read a sweep: ``out_dir`` is a case's out/ folder or its out/sim/ folder."""
    out_dir = Path(out_dir)
    directory = out_dir if (out_dir / "sweep.npz").exists() else out_dir / "sim"
    path = directory / "sweep.npz"
    with read_npz(path, version=readable_version(path, "sweep"), what="sweep") as (z, _):
        crit = float(z["critical_speed_numerical"])
        return SweepResult(
            directory=directory, omega=z["omega"], motion=tuple(z["motion"].tolist()),
            max_amplitude_casing=z["max_amplitude_casing"],
            max_amplitude_disk=z["max_amplitude_disk"],
            contact_fraction=z["contact_fraction"], growth_rate=z["growth_rate"],
            tail_amplitude=z["tail_amplitude"], confidence=tuple(z["confidence"].tolist()),
            reason=tuple(z["reason"].tolist()),
            files=tuple(z["files"].tolist()),
            critical_speed_numerical=None if np.isnan(crit) else crit,
            info=json.loads(str(z["info"])),
            solver_failures=z["solver_failures"].astype(np.int64)
            if "solver_failures" in z.files else None,
            revolutions=z["revolutions"].astype(float) if "revolutions" in z.files else None,
            kick_low=z["kick_low"].astype(float) if "kick_low" in z.files else None,
            kick_high=z["kick_high"].astype(float) if "kick_high" in z.files else None,
            gap_harmonic=z["gap_harmonic"].astype(np.int64)
            if "gap_harmonic" in z.files else None,
            **{name: tuple(z[name].tolist()) for name in Row.PATTERNS if name in z.files},
            tail_energy_nd=z["tail_energy_nd"].astype(float) if "tail_energy_nd" in z.files
            else None,
            rub_share=z["rub_share"].astype(float) if "rub_share" in z.files else None,
            rub_members=z["rub_members"].astype(np.int64) if "rub_members" in z.files
            else None,
            **{name: z[name].astype(float) for name in Row.LIMITS if name in z.files})
