"""``modalrub calibrate``: a beam case's disk springs fitted to target critical speeds, and
the warning of ``modalrub show`` when a case's springs were fitted for another geometry
(docs/calibration.md).

The fit is ``beam.calibrate.fit_springs`` on the case's own disk, casing, materials,
discretisation and radial root spring; the targets are ``[calibration]``'s (the paper's by
default) or ``--targets``. The fitted case is the case with the three springs and the
``[calibration]`` record replaced, written by ``modalrub.loading.case_text`` (every key that
differs from its default; the original's comments are not kept) under a header that gives
the targets, the achieved critical speeds and the residual, to a temporary file renamed
when complete.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import sys
import tempfile
import time
from pathlib import Path

from modalrub.errors import CaseError, InputError
from modalrub.schema import Case

__all__ = ["BEAM_TYPES", "TOLERANCE", "calibrate", "fitted_case", "parse_targets",
           "springs_warning", "write_text"]

BEAM_TYPES = ("beam", "beam-full")
TOLERANCE = 1e-3  # the largest relative error of Omega_ct a fit may leave (0.1%)
PROGRESS_AFTER = 3.0  # s: a fit that takes longer says how far it is on stderr
_SPRINGS = ("root_tangential_stiffness", "root_rotational_stiffness", "coupling_stiffness")


def parse_targets(text: str) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """``--targets 3=301.56,4=343.58`` as ((k...), (Omega_ct...)); InputError naming the
    option."""
    ks, targets = [], []
    for item in (t.strip() for t in text.split(",")):
        k_text, sep, value_text = item.partition("=")
        try:
            k = int(k_text)
            value = float(value_text)
        except ValueError:
            k = value = None
        if not sep or k is None:
            raise InputError(f"--targets: expected k=OMEGA,... (a nodal diameter, then its "
                             f"critical speed in rad/s, e.g. 3=301.56,4=343.58), got {item!r}")
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"--targets: k = {k}: expected a critical speed in rad/s > 0, "
                             f"got {value_text.strip()}")
        if k in ks:
            raise InputError(f"--targets: k = {k} given twice")
        ks.append(k)
        targets.append(value)
    return tuple(ks), tuple(targets)


def _check_ks(case: Case, ks, where: str) -> None:
    """Each k a nodal diameter with a pair on both structures: 2 <= k < N/2 and
    2 k < beam.casing_elements."""
    n, n_el = case.disk.n_blades, case.beam.casing_elements
    for k in ks:
        if not (k >= 2 and 2 * k < n and 2 * k < n_el):
            top = min((n - 1) // 2, (n_el - 1) // 2)
            raise InputError(f"{where}: k = {k:g}: expected a nodal diameter in [2, {top}] "
                             f"(below N/2 for N = {n} and below half the casing's {n_el} "
                             "elements)")


def calibrate(case: Case, ks=None, targets=None, *, progress=None):
    """The ``beam.calibrate.SpringFit`` of ``case``'s springs to ``targets`` at ``ks`` (by
    default the case's [calibration]); InputError for a case that is not a beam case, a
    nodal diameter out of range or targets the springs cannot reach within
    :data:`TOLERANCE`."""
    from beam.calibrate import START, fit_springs
    from modalrub.stages import geometry

    if case.model.type not in BEAM_TYPES:
        raise CaseError(case.path, "model.type", "calibrate fits the 1D beam model's disk "
                        f"springs: expected one of {', '.join(map(repr, BEAM_TYPES))}, got "
                        f"{case.model.type!r}")
    where_ks = where_targets = "--targets"
    if ks is None:
        ks = tuple(int(k) for k in case.calibration.nodal_diameters)
        targets = tuple(case.calibration.targets)
        where_ks = f"{case.path}: calibration.nodal_diameters"
        where_targets = f"{case.path}: calibration.targets"
    _check_ks(case, ks, where_ks)
    d, c, b = case.disk, case.casing, case.beam
    disk, casing = geometry(case)
    try:
        fit = fit_springs(disk, casing, ks=ks, targets=targets, n_nodes=b.blade_nodes,
                          young=d.young, density=d.density,
                          root_radial=b.root_radial_stiffness,
                          casing_elements=b.casing_elements, casing_young=c.young,
                          casing_density=c.density, tolerance=TOLERANCE / 2,
                          starts=(tuple(getattr(b, k) for k in _SPRINGS), START),
                          progress=progress)
    except ValueError as err:  # a target below what the casing alone gives
        raise InputError(f"{where_targets}: {err}") from None
    if not fit.residual <= TOLERANCE:
        raise InputError(f"{where_targets}: the three springs reach the targets only within "
                         f"{100 * fit.residual:.3g}% for this geometry ({_achieved(fit)}); "
                         f"expected within {100 * TOLERANCE:g}%: nothing written")
    return fit


def _achieved(fit) -> str:
    return ", ".join(f"k = {k}: {w:.2f} for {t:g} rad/s"
                     for k, w, t in zip(fit.ks, fit.critical_speeds, fit.targets, strict=True))


def fitted_case(case: Case, fit, target: Path, text: str | None = None) -> tuple[Case, str]:
    """The case with the fitted springs and the [calibration] record, and its case.toml
    text: ``text`` (the case's own file) with the three spring values and the
    [calibration] table replaced, its comments and layout kept, when that reads back to the
    fitted case; else ``modalrub.loading.case_text`` (every key that differs from its
    default, no comments)."""
    from modalrub.loading import case_text, parse_case

    d = case.disk
    spec = case.replace(
        path=target.resolve(),
        beam=dataclasses.replace(case.beam, **dict(zip(_SPRINGS, fit.springs, strict=True))),
        calibration=dataclasses.replace(
            case.calibration, nodal_diameters=tuple(float(k) for k in fit.ks),
            targets=tuple(fit.targets), n_blades=d.n_blades, blade_length=d.blade_length,
            lean=d.lean, curvature=d.curvature))
    header = [
        f"modalrub calibrate of {case.path}:",
        "the [beam] springs root_tangential_stiffness, root_rotational_stiffness and",
        f"coupling_stiffness fitted to [calibration]'s targets for N = {d.n_blades}, blade",
        f"length {d.blade_length:g} m, lean {d.lean:g}, curvature {d.curvature:g} "
        "(docs/calibration.md).",
        *(f"achieved Omega_ct, k = {k}: {w:.4f} rad/s (target {t:g}, {100 * (w / t - 1):+.4f}%)"
          for k, w, t in zip(fit.ks, fit.critical_speeds, fit.targets, strict=True)),
        f"residual (largest relative error of Omega_ct): {fit.residual:.3g}, the springs",
        f"rounded to {fit.digits} significant digits ({fit.fit_residual:.3g} before rounding)"]
    if text is not None:
        edited = _edited(text, fit, spec, header)
        try:
            if edited is not None and parse_case(edited, target) == spec:
                return spec, edited
        except CaseError:
            pass
    text = case_text(spec, header="\n".join(
        header + ["every other key as in that case (its comments are not kept)"]))
    if parse_case(text, target) != spec:  # pragma: no cover - a serialiser bug
        raise RuntimeError("case_text does not read back to the same case")
    return spec, text


def _number(value: float, digits: int) -> str:
    """A spring as the paper cases spell it: 1.67e5."""
    mantissa, exponent = f"{value:.{digits - 1}e}".split("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


_SECTION = re.compile(r"^\s*\[\s*([A-Za-z0-9_.\"' -]+?)\s*\]\s*(#.*)?$")


def _edited(text: str, fit, spec: Case, header: list[str]) -> str | None:
    """``text`` with the springs' values in [beam] replaced (added under [beam] where the
    file leaves them out) and its [calibration] table, if any, replaced by the new record at
    the end; None when the file has no plain [beam] table to edit."""
    lines = text.splitlines()
    section, out, beam_at, seen = None, [], None, set()
    values = dict(zip(_SPRINGS, fit.springs, strict=True))
    for line in lines:
        m = _SECTION.match(line)
        if m:
            section = m.group(1).strip()
            if section == "beam":
                beam_at = len(out) + 1
            if section == "calibration":
                continue
        if section == "calibration":
            continue
        if section == "beam":
            k = re.match(r"^(\s*)([A-Za-z_]+)(\s*=\s*)([^#]*?)(\s*#.*)?$", line)
            if k and k.group(2) in values:
                seen.add(k.group(2))
                line = (f"{k.group(1)}{k.group(2)}{k.group(3)}"
                        f"{_number(values[k.group(2)], fit.digits)}"
                        f"{k.group(5) or ''}")
        out.append(line)
    missing = [f"{name} = {_number(values[name], fit.digits)}" for name in _SPRINGS
               if name not in seen]
    if beam_at is None:
        if any(re.match(r"^\s*beam\s*[.=]", line) for line in lines):
            return None  # beam.* as dotted keys: left to case_text
        out += ["", "[beam]"] + missing
    else:
        out[beam_at:beam_at] = missing
    while out and not out[-1].strip():
        out.pop()
    cal = spec.calibration
    record = ["", "[calibration]  # the fit the [beam] springs come from (modalrub calibrate)",
              "nodal_diameters = [" + ", ".join(str(k) for k in fit.ks) + "]",
              "targets = [" + ", ".join(repr(t) for t in cal.targets) + "]  # rad/s, Omega_ct",
              f"n_blades = {cal.n_blades}", f"blade_length = {cal.blade_length!r}",
              f"lean = {cal.lean!r}", f"curvature = {cal.curvature!r}"]
    return "\n".join([f"# {h}" for h in header] + [""] + out + record) + "\n"


def write_text(path: Path, text: str) -> None:
    """``text`` into ``path`` through a temporary file in the same folder, renamed when
    complete (nothing half-written under the name); the file takes the umask."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class _Progress:
    """After :data:`PROGRESS_AFTER` seconds, a line on stderr every few seconds."""

    def __init__(self, name: str):
        self.name, self.start, self.last = name, time.monotonic(), 0.0

    def __call__(self, evaluations: int, error: float) -> None:
        now = time.monotonic() - self.start
        if now >= PROGRESS_AFTER and now - self.last >= PROGRESS_AFTER:
            self.last = now
            print(f"modalrub: calibrate {self.name}: {evaluations} evaluations, Omega_ct "
                  f"within {100 * error:.3g}% so far ({now:.0f} s)", file=sys.stderr,
                  flush=True)


def command(case: Case, *, targets: str | None, out: str | None) -> int:
    """``modalrub calibrate``: fit, write, print (module docstring)."""
    ks = values = None
    if targets is not None:
        ks, values = parse_targets(targets)
    target = Path(out) if out is not None else case.directory / "case.calibrated.toml"
    if target.is_dir():
        raise InputError(f"--out: {target}: a directory; expected the path of the file to "
                         "write")
    if not target.parent.is_dir():
        raise InputError(f"--out: {target}: no such directory {target.parent}")
    fit = calibrate(case, ks, values, progress=_Progress(case.name))
    spec, text = fitted_case(case, fit, target, case.path.read_text(encoding="utf-8"))
    write_text(target, text)
    d, b = case.disk, case.beam
    was = ", ".join(_number(getattr(b, k), 8) for k in _SPRINGS)
    print(f"{case.name}: disk springs fitted for N = {d.n_blades}, blade length "
          f"{d.blade_length:g} m, lean {d.lean:g}, curvature {d.curvature:g}")
    t, r, cpl = (_number(v, fit.digits) for v in fit.springs)
    print(f"  root_tangential_stiffness = {t} N/m, root_rotational_stiffness = {r} N m/rad,")
    print(f"  coupling_stiffness = {cpl} N/m (the case's: {was})")
    print("     k  target (rad/s)  achieved (rad/s)    error")
    for k, w, tg in zip(fit.ks, fit.critical_speeds, fit.targets, strict=True):
        print(f"  {k:4d} {tg:15.2f} {w:17.2f}  {100 * (w / tg - 1):+7.3f}%")
    print(f"  residual {100 * fit.residual:.3g}% (springs rounded to {fit.digits} digits; "
          f"{100 * fit.fit_residual:.2g}% before rounding), {fit.evaluations} evaluations")
    try:  # as the user would type it, from here
        shown = target.resolve().relative_to(Path.cwd())
    except ValueError:
        shown = target
    print(f"  written: {shown}")
    return 0


def _differs(a: float, b: float) -> bool:
    return not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def springs_warning(case: Case) -> str | None:
    """One line when a beam case's N, blade length or lean (its own, or a value its study
    grid takes) is not the one its springs were fitted for ([calibration]), else None."""
    if case.model.type not in BEAM_TYPES:
        return None
    cal, d = case.calibration, case.disk
    checked = (("n_blades", "N = {}"), ("blade_length", "blade length {} m"),
               ("lean", "lean {}"))
    grid = case.grid
    own, gridded = [], []
    for name, form in checked:
        recorded = getattr(cal, name)
        if _differs(getattr(d, name), recorded):
            own.append(form.format(f"{getattr(d, name):g}"))
        for v in grid.get(f"disk.{name}", ()):
            if _differs(v, recorded):
                gridded.append(f"the study grid's disk.{name} = {v:g}")
    if not own and not gridded:
        return None
    fitted = ", ".join(form.format(f"{getattr(cal, name):g}") for name, form in checked)
    todo = f"modalrub calibrate {case.directory} refits them for this geometry" if own else \
        "one set of springs serves the whole grid; modalrub calibrate fits one geometry"
    return (f"warning: the disk springs were fitted for {fitted} ([calibration]), not for "
            f"{', '.join(dict.fromkeys(own + gridded))}: the critical speeds are not those "
            f"of the fit ({todo})")
