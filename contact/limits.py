"""The linear range: each run's peak stress against its structure's yield strength, and its
peak rotation against the small-rotation limit.

The integrator records the largest von Mises stress and the largest rotation of each
structure over a run's outputs (the beam model: the outer fibres at the ring nodes and the
blade roots, the sections' rotations at every node; the 2D model: the boundary vertices;
contact.integrator, Row ``max_stress_*``, ``max_rotation_*``). A run whose peak stress passes
the yield strength has left the range a linear elastic model describes; one whose rotation
passes the limit has left the range of its linear kinematics (sin theta ~ theta, cos theta ~
1, and the strain's neglected 1/2 theta^2; docs/model.md 3.5). Its amplitudes and verdict are
then those of a structure that would have yielded, or stiffened. :func:`linear_range_warnings`
gives ``modalrub show``'s and the report's lines for the rows of a sweep or a map; the limits
are the case's ``[limits]`` keys, applied when the results are read (changing them reruns no
run; the report is redrawn).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

__all__ = ["PARTS", "LIMIT_FIELDS", "field_unit", "linear_range_warnings", "mpa",
           "over_limit", "rotation_warnings", "speed_ranges", "stress_warnings"]

PARTS = ("casing", "disk")
# a run's row's linear-range fields (contact.results.Row), units by field_unit
LIMIT_FIELDS = ("max_stress_casing", "max_stress_casing_at", "max_stress_casing_radius",
                "max_stress_disk", "max_stress_disk_at", "max_stress_disk_radius",
                "tail_stress_casing", "tail_stress_disk",
                "max_rotation_casing", "max_rotation_casing_at", "max_rotation_disk",
                "max_rotation_disk_at", "tail_rotation_casing", "tail_rotation_disk")
_FRAME = {"casing": "fixed frame", "disk": "rotating frame"}


def field_unit(name: str) -> str:
    """The unit of a :data:`LIMIT_FIELDS` field: "deg", "m", "rad" or "pa"."""
    if name.endswith("_at"):
        return "deg"
    if name.endswith("_radius"):
        return "m"
    return "rad" if "rotation" in name else "pa"


def mpa(pascal: float) -> str:
    """A stress in MPa as a reviewer reads it: whole MPa, or 3 digits beyond a million
    (a diverged run's)."""
    v = pascal / 1e6
    return f"{v:.0f}" if abs(v) < 1e6 else f"{v:.3g}"


def speed_ranges(speeds: Sequence[float], picked: Sequence[bool]) -> str:
    """The picked speeds as runs of neighbours in the sweep: "325-345, 380-385 rad/s"."""
    runs, start = [], None
    for i, hit in enumerate([*picked, False]):
        if hit and start is None:
            start = i
        elif not hit and start is not None:
            a, b = speeds[start], speeds[i - 1]
            runs.append(f"{a:g}" if start == i - 1 else f"{a:g}-{b:g}")
            start = None
    return ", ".join(runs) + " rad/s" if runs else ""


def over_limit(row: Mapping, what: str, part: str, limit: float) -> bool | None:
    """Whether a row's peak ``what`` ("stress" or "rotation") of ``part`` over the run passes
    ``limit`` (None: not known)."""
    peak = row.get(f"max_{what}_{part}")
    return None if peak is None else peak > limit


def _where(row: Mapping, what: str, part: str) -> str:
    at = row.get(f"max_{what}_{part}_at")
    if at is None:
        return ""
    radius = row.get(f"max_{what}_{part}_radius")
    r = "" if radius is None else f", r = {1e3 * radius:.0f} mm"
    return f" (at {at:.0f} deg{r}, {_FRAME[part]})"


# by measure: the limit in words, its case key, the model it bounds, its values in words
_MEASURES = {
    "stress": ("its yield strength", "limits.{}_yield_strength", "a linear elastic model",
               lambda v: f"{mpa(v)} MPa"),
    "rotation": ("the small-rotation limit", "limits.max_rotation", "linear kinematics",
                 lambda v: f"{v:.3g} rad = {v * 57.29577951308232:.3g} deg"),
}


def _warnings(rows: Sequence[Mapping], what: str, limits: Mapping[str, float]) -> list[str]:
    """The lines of :func:`stress_warnings` for ``what`` ("stress" or "rotation")."""
    name, key, model, show = _MEASURES[what]
    out = []
    speeds = [r["omega"] for r in rows]
    for part in PARTS:
        over = [over_limit(r, what, part, limits[part]) is True for r in rows]
        if not any(over):
            continue
        peak = f"max_{what}_{part}"
        top = max((r for r, o in zip(rows, over, strict=True) if o), key=lambda r: r[peak])
        line = (f"warning: the {part}'s peak {what} passes {name} ({show(limits[part])}, "
                f"{key.format(part)}) at {sum(over)} of {len(rows)} speeds "
                f"({speed_ranges(speeds, over)}), up to {show(top[peak])} at "
                f"{top['omega']:g} rad/s{_where(top, what, part)}")
        tails = [r.get(f"tail_{what}_{part}") for r in rows]
        if any(t is None for t in tails):  # records written before the tails were kept
            out.append(line + f": {model} does not describe these runs")
            continue
        over_tail = [t > limits[part] for t in tails]
        if any(over_tail):
            out.append(f"{line}; over the runs' tails at {sum(over_tail)} "
                       f"({speed_ranges(speeds, over_tail)}), up to {show(max(tails))}: "
                       f"{model} does not describe these runs")
        else:
            out.append(f"{line}; the tails stay below it (up to {show(max(tails))}): {model} "
                       "does not describe the starts (the pulse and the first contacts)")
    return out


def stress_warnings(rows: Sequence[Mapping], yields: Mapping[str, float]) -> list[str]:
    """One ``warning:`` line per structure whose peak von Mises stress passes its yield
    strength (``yields``: Pa by part) at any of ``rows`` (a sweep's rows in its order, as
    summary.json holds them), saying whether the rubbing itself (the runs' tails) does, or
    only the start (the pulse that the case uses to start contact, and the first contacts)."""
    return _warnings(rows, "stress", yields)


def rotation_warnings(rows: Sequence[Mapping], max_rotation: float) -> list[str]:
    """The same for the peak rotation against ``max_rotation`` (rad, limits.max_rotation)."""
    return _warnings(rows, "rotation", dict.fromkeys(PARTS, max_rotation))


def linear_range_warnings(rows: Sequence[Mapping], yields: Mapping[str, float],
                          max_rotation: float) -> list[str]:
    """:func:`stress_warnings` then :func:`rotation_warnings`."""
    return stress_warnings(rows, yields) + rotation_warnings(rows, max_rotation)
