"""The linear range: each run's peak fibre stress against its structure's yield strength.

The integrator records the largest axial fibre stress of each structure over a run's outputs
(the casing at its ring nodes, the blades at their roots; contact.integrator, Row
``max_stress_*``). A run whose peak passes the yield strength has left the range a linear
elastic model describes: its amplitudes and its verdict are those of a structure that would
have yielded. :func:`stress_warnings` gives ``modalrub show``'s and the report's lines for the
rows of a sweep or a map; the yield strengths are the case's ``[limits]`` keys, applied when
the results are read (changing them reruns no run; the report is redrawn).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

__all__ = ["PARTS", "STRESS_FIELDS", "mpa", "over_yield", "speed_ranges", "stress_warnings"]

PARTS = ("casing", "disk")
# a run's row's stress fields (contact.results.Row): Pa, and deg for the _at ones
STRESS_FIELDS = ("max_stress_casing", "max_stress_casing_at", "max_stress_disk",
                 "max_stress_disk_at", "tail_stress_casing", "tail_stress_disk")
_WHERE = {"casing": "the ring node at {:.0f} deg", "disk": "the root of the blade at {:.0f} deg"}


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


def over_yield(row: Mapping, part: str, yield_strength: float) -> bool | None:
    """Whether a row's peak stress of ``part`` over the run passes ``yield_strength`` (None:
    not known)."""
    peak = row.get(f"max_stress_{part}")
    return None if peak is None else peak > yield_strength


def stress_warnings(rows: Sequence[Mapping], yields: Mapping[str, float]) -> list[str]:
    """One ``warning:`` line per structure whose peak fibre stress passes its yield
    strength (``yields``: Pa by part) at any of ``rows`` (a sweep's rows in its order, as
    summary.json holds them), saying whether the rubbing itself (the runs' tails) does, or
    only the start (the pulse that the case uses to start contact, and the first contacts)."""
    out = []
    speeds = [r["omega"] for r in rows]
    for part in PARTS:
        over = [over_yield(r, part, yields[part]) is True for r in rows]
        if not any(over):
            continue
        key = f"max_stress_{part}"
        top = max((r for r, o in zip(rows, over, strict=True) if o), key=lambda r: r[key])
        at = top.get(f"{key}_at")
        where = "" if at is None else " (" + _WHERE[part].format(at) + ")"
        line = (f"warning: the {part}'s peak fibre stress passes its yield strength "
                f"({mpa(yields[part])} MPa, limits.{part}_yield_strength) at {sum(over)} of "
                f"{len(rows)} speeds ({speed_ranges(speeds, over)}), up to {mpa(top[key])} "
                f"MPa at {top['omega']:g} rad/s{where}")
        tails = [r.get(f"tail_stress_{part}") for r in rows]
        if any(t is None for t in tails):  # records written before the tails were kept
            out.append(line + ": a linear elastic model does not describe these runs")
            continue
        over_tail = [t > yields[part] for t in tails]
        if any(over_tail):
            hot = max(tails)
            out.append(f"{line}; over the runs' tails at {sum(over_tail)} "
                       f"({speed_ranges(speeds, over_tail)}), up to {mpa(hot)} MPa: a linear "
                       "elastic model does not describe these runs")
        else:
            out.append(f"{line}; the tails stay below it (up to {mpa(max(tails))} MPa): a "
                       "linear elastic model does not describe the starts (the pulse and "
                       "the first contacts)")
    return out
