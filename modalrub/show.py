"""``modalrub show``: a case's results from its ``out/summary.json``, in words, as JSON or as
CSV (:func:`show`).

What it reads of the summary is checked first (:func:`_check_summary`: a hand-edited or
truncated file is one line naming the file and the key, not a traceback), and compared with
the case and the code as they are now (``modalrub.driver.status``): a result a rerun would
replace is said to be stale. In words: the frequencies and critical speeds, the basis, the
motion at each swept speed, the rubbing patterns, the coincidences, the peak stresses and
rotations against the case's ``[limits]``, which model gave the verdicts, a study's map,
the warnings (among them, springs fitted for another N, blade length or lean than the case's:
``modalrub.calibration.springs_warning``) and the provenance. ``--csv`` gives the sweep rows
(:func:`_sweep_csv`), ``--map-csv`` a study's map (``modalrub.stages.study.map_csv``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys

from contact.limits import LIMIT_FIELDS, field_unit
from modalrub.schema import Case

__all__ = ["show"]


def _fmt(value, spec=".2f", missing="-"):
    return missing if value is None else format(value, spec)


_RPM = 60.0 / (2.0 * math.pi)  # rpm per rad/s
_HZ = 1.0 / (2.0 * math.pi)  # Hz per rad/s
_CSV_COLUMNS = ("omega", "omega_ratio", "motion", "tail_amplitude", "growth_rate",
                "contact_fraction", "max_amplitude_casing", "max_amplitude_disk", "confidence",
                "reason",
                "revolutions", "kick_low", "kick_high", "rub_share", "rub_members",
                "gap_harmonic", "gap_pattern", "force_pattern", "energy_pattern",
                "family_pattern", *LIMIT_FIELDS)


# doit's reasons that only say the set of a stage's input files changed: a run with
# `--set study.grid...` adds the map to the report's inputs, which the case file (all that
# show reads) does not have, so they alone do not make a result stale
_INPUT_SET = {"added file dep", "removed file dep"}


def _stale_now(statuses) -> dict:
    """{stage: reasons} of the stages a rerun would replace, in order (driver.status); a
    stage stale only through an earlier one counts only where that one does."""
    out: dict = {}
    for st in statuses:
        if st.state != "stale":
            continue
        own = [r for r in st.reasons if r not in _INPUT_SET]
        if own == ["an earlier stage will rerun"] and not out:
            continue
        if own:
            out[st.name] = own
    return out


def _stale_text(stale: dict) -> str:
    """"simulate (case changed: [contact]), report (...)": the stale stages and why."""
    return ", ".join(f"{name} ({'; '.join(why)})" if why else name
                     for name, why in stale.items())


def _sweep_csv(case_name: str, summary: dict) -> str:
    """The sweep rows as CSV: the case, the speed in rad/s and rpm, then _CSV_COLUMNS (SI)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["case", "omega_rad_s", "omega_rpm", "omega_ratio", "motion",
                "tail_amplitude_m", "growth_rate_1_s", "contact_fraction",
                "max_amplitude_casing_m", "max_amplitude_disk_m",
                "confidence", "reason", "revolutions", "kick_low_clearances",
                "kick_high_clearances", "rub_share", "rub_members", "gap_harmonic",
                "gap_pattern", "force_pattern", "energy_pattern", "family_pattern",
                *(f"{k}_{field_unit(k)}" for k in LIMIT_FIELDS)])
    for r in summary.get("sweep", []):
        w.writerow([case_name, r["omega"], round(r["omega"] * _RPM, 3),
                    *("" if r.get(c) is None else r[c] for c in _CSV_COLUMNS[1:])])
    return buf.getvalue()


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


_NUMBER, _TEXT, _FLAG = ("a number", _is_number), ("text", lambda v: isinstance(v, str)), \
    ("true or false", lambda v: isinstance(v, bool))
_MAYBE_NUMBER = ("a number or null", lambda v: v is None or _is_number(v))
_MAYBE_TEXT = ("text or null", lambda v: v is None or isinstance(v, str))
_MAYBE_TABLE = ("two lists of numbers of one length, or null", lambda v: v is None or (
    isinstance(v, list) and len(v) == 2 and
    all(isinstance(p, list) and all(_is_number(x) for x in p) for p in v) and
    len(v[0]) == len(v[1])))
# what show and show --csv read of summary.json, by key (sweep rows, "basis", "verdicts")
_SUMMARY_NUMBERS = ("critical_speed_analytic", "omega_c", "omega_bd")
_ROW_KEYS = {"omega": _NUMBER, "omega_ratio": _MAYBE_NUMBER, "growth_rate": _MAYBE_NUMBER,
             "motion": _TEXT, "contact_fraction": _NUMBER,
             "confidence": _TEXT, "tail_amplitude": _NUMBER, "max_amplitude_casing": _NUMBER,
             "max_amplitude_disk": _NUMBER, "reason": _TEXT, "revolutions": _NUMBER,
             "kick_low": _MAYBE_NUMBER, "kick_high": _MAYBE_NUMBER,
             "rub_share": _MAYBE_NUMBER, "rub_members": _MAYBE_NUMBER,
             "gap_harmonic": _MAYBE_NUMBER, "gap_pattern": _MAYBE_TEXT,
             "force_pattern": _MAYBE_TEXT, "energy_pattern": _MAYBE_TEXT,
             "family_pattern": _MAYBE_TEXT, "tail_energy_nd": _MAYBE_TABLE,
             **dict.fromkeys(LIMIT_FIELDS, _MAYBE_NUMBER)}
_ROW_REQUIRED = ("omega", "motion", "contact_fraction", "confidence")
_BASIS_KEYS = {"name": _TEXT, "modes": _NUMBER, "casing_modes": _NUMBER,
               "disk_modes": _NUMBER, "max_frequency": _MAYBE_NUMBER}
_VERDICT_KEYS = {"route": _TEXT, "cheap": _TEXT, "reference": _TEXT, "reason": _TEXT,
                 "checked": _NUMBER, "disagreed": _NUMBER, "tolerance": _MAYBE_NUMBER,
                 "escalated": _FLAG, "step_ratio": _NUMBER, "direct_ratio": _NUMBER}
_COINCIDENCE_KEYS = {"speed": _NUMBER, "casing_nd": _NUMBER, "casing_family": _NUMBER,
                     "disk_nd": _NUMBER, "disk_family": _NUMBER, "kind": _TEXT}
_MAP_COUNTS = ("combinations", "runs", "equivalent_runs", "computed", "cached")
_MAP_ROW_KEYS = {"omega": _NUMBER, "motion": _TEXT, "contact_fraction": _NUMBER,
                 "tail_amplitude": _NUMBER, "confidence": _TEXT,
                 "critical_speed_analytic": _MAYBE_NUMBER, "reason": _TEXT, "point": _TEXT}
_MAP_ROW_OPTIONAL = dict.fromkeys(("omega_ratio", "growth_rate", *LIMIT_FIELDS),
                                  _MAYBE_NUMBER)
_VERDICT_REQUIRED = {"unchecked": ("cheap", "reason"), "direct": ("cheap", "reference"),
                     "checked": ("cheap", "reference", "checked", "disagreed", "tolerance",
                                 "escalated")}


def _check_summary(path, s: dict) -> None:
    """The keys of a summary.json that show reads, each of the type it writes (DamagedFileError
    naming the file and the key: a hand-edited or truncated summary is one line, not a
    traceback)."""
    from contact.encoding import MOTIONS
    from rom.files import DamagedFileError

    def bad(key, what, value):
        raise DamagedFileError(f"{path}: {key}: expected {what}, got {json.dumps(value)[:40]} "
                               "(modalrub run rewrites it)")

    def table(key, value, spec, required=()):
        if not isinstance(value, dict):
            bad(key, "an object", value)
        for k in required:
            if k not in value:
                raise DamagedFileError(f"{path}: {key}.{k}: missing (modalrub run rewrites "
                                       "it)")
        for k, (what, ok) in spec.items():
            if k in value and not ok(value[k]):
                bad(f"{key}.{k}", what, value[k])

    if "frequencies" in s:
        f = s["frequencies"]
        table("frequencies", f, {}, ("casing", "disk"))
        for part in ("casing", "disk"):
            table(f"frequencies.{part}", f[part], {})
            for kk, w in f[part].items():
                if not kk.lstrip("-").isdigit():
                    bad(f"frequencies.{part}", "nodal diameters as keys", kk)
                if not _MAYBE_NUMBER[1](w):
                    bad(f"frequencies.{part}.{kk}", _MAYBE_NUMBER[0], w)
        for k in _SUMMARY_NUMBERS:
            if not _is_number(s.get(k)):
                bad(k, "a number", s.get(k))
    if "basis" in s:
        table("basis", s["basis"], _BASIS_KEYS, ("name", "modes", "casing_modes",
                                                 "disk_modes"))
    if "verdicts" in s:
        v = s["verdicts"]
        table("verdicts", v, _VERDICT_KEYS)
        route = v.get("route", "checked")
        if route not in _VERDICT_REQUIRED:
            bad("verdicts.route", "one of " + ", ".join(_VERDICT_REQUIRED), route)
        table("verdicts", v, {}, _VERDICT_REQUIRED[route])
    if "sweep" in s:
        rows = s["sweep"]
        if not isinstance(rows, list):
            bad("sweep", "a list of rows", rows)
        for i, r in enumerate(rows):
            table(f"sweep[{i}]", r, _ROW_KEYS, _ROW_REQUIRED)
            if r["motion"] not in MOTIONS:
                bad(f"sweep[{i}].motion", "one of " + ", ".join(MOTIONS), r["motion"])
        if not _MAYBE_NUMBER[1](s.get("critical_speed_numerical")):
            bad("critical_speed_numerical", _MAYBE_NUMBER[0], s.get("critical_speed_numerical"))
    if "coincidences" in s:
        if not isinstance(s["coincidences"], list):
            bad("coincidences", "a list", s["coincidences"])
        from rom.coincidence import KINDS
        for i, c in enumerate(s["coincidences"]):
            table(f"coincidences[{i}]", c, _COINCIDENCE_KEYS, tuple(_COINCIDENCE_KEYS))
            if c["kind"] not in KINDS:
                bad(f"coincidences[{i}].kind", "one of " + ", ".join(KINDS), c["kind"])
    if "run_settings" in s:
        table("run_settings", s["run_settings"], {"method": _TEXT, "friction": _NUMBER},
              ("method", "friction"))
    if "map" in s and "study" in s:  # what _show_map and map_csv read
        info = s["study"]
        table("study", info, {k: _NUMBER for k in _MAP_COUNTS} | {
            "engine": _TEXT, "speed_unit": _TEXT, "adaptive": _FLAG,
            "refine_tolerance": _MAYBE_NUMBER}, ("keys", *_MAP_COUNTS, "engine",
                                                 "speed_unit"))
        keys = info["keys"]
        if not (isinstance(keys, list) and all(isinstance(k, str) for k in keys)):
            bad("study.keys", "a list of case keys", keys)
        if not isinstance(s["map"], list):
            bad("map", "a list of rows", s["map"])
        for i, r in enumerate(s["map"]):
            table(f"map[{i}]", r, _MAP_ROW_KEYS | _MAP_ROW_OPTIONAL, (*_MAP_ROW_KEYS, *keys))
            if r["motion"] not in MOTIONS:
                bad(f"map[{i}].motion", "one of " + ", ".join(MOTIONS), r["motion"])
    for k in ("stages", "provenance"):
        if k in s and not isinstance(s[k], dict):
            bad(k, "an object", s[k])
    # a stage said up to date holds its part (a summary cut by hand would show nothing of it)
    stages = s.get("stages", {})
    for stage, k in (("simulate", "sweep"), ("study", "map"), ("study", "study")):
        if stages.get(stage) == "up to date" and k not in s:
            raise DamagedFileError(f"{path}: {k}: missing, while its stage {stage} is up to "
                                   "date (modalrub run rewrites it)")
    if "map" in s and "study" not in s:
        raise DamagedFileError(f"{path}: study: missing beside the map (modalrub run "
                               "rewrites it)")
    if "warnings" in s and not (isinstance(s["warnings"], list) and
                                all(isinstance(x, str) for x in s["warnings"])):
        bad("warnings", "a list of text", s["warnings"])


def show(cases: list[Case], *, as_json: bool = False, as_csv: bool = False,
         map_csv: bool = False) -> int:
    """``modalrub show`` of the loaded ``cases``: their results in words, or with
    ``as_json`` as JSON (one object per case and line), ``as_csv`` the sweeps as CSV,
    ``map_csv`` the studies' maps as CSV (one header for all). Returns 1 when a case's
    summary is damaged or, as JSON or CSV, when a case has none (or no sweep, or no map, for
    the CSV), else 0."""
    from contact import guard
    from contact.results import ensemble_count, kick_bracket, verdict_source
    from modalrub import driver
    from modalrub.calibration import springs_warning
    from rom.files import DamagedFileError

    header, code = True, 0
    data = as_json or as_csv or map_csv  # stdout is data
    maps: list = []  # --map-csv: (case, summary), written once all are read (one header)
    for case in cases:
        path = driver.summary_path(case)
        springs = springs_warning(case)  # fitted for another geometry (docs/calibration.md)
        if springs and data:  # stdout is data
            print(f"modalrub: {case.name}: {springs}", file=sys.stderr)
        if not path.is_file():
            if data:  # stdout is data: say it on stderr, and fail
                print(f"modalrub: {case.name}: no results yet (run: modalrub run "
                      f"{case.directory})", file=sys.stderr)
                code = 1
                continue
            print(f"{case.name}: no results yet (run: modalrub run {case.directory})")
            if springs:
                print(f"  {springs}")
            for line in guard.warnings(guard.setup_of_case(case)):
                print(f"  {line}")
            continue
        try:
            try:
                s = json.loads(path.read_text(encoding="utf-8"))
                if not isinstance(s, dict):
                    raise ValueError("not a JSON object")
            except (UnicodeDecodeError, ValueError) as err:
                raise DamagedFileError(f"{path}: not a readable summary ({err}); modalrub "
                                       f"run {case.directory} rewrites it") from None
            _check_summary(path, s)
        except DamagedFileError as err:  # said, and the other cases shown
            print(f"modalrub: {err}", file=sys.stderr)
            code = 1
            continue
        # what was computed against the case as it is now: a stage that would rerun (its case
        # sections, inputs or code changed since) makes what it wrote stale
        stale = _stale_now(driver.status(case))
        if stale:
            s["stale"] = stale
        if "sweep" in s:  # the linear range, by the case's limits as they are now
            s["limits"] = _limits(s["sweep"], case)
        if "map" in s and "study" in s:
            s.setdefault("limits", _limits([], case))["map_warnings"] = _map_limits(s, case)
        if as_json:  # one JSON object per case and line
            print(json.dumps(s))
            continue
        if stale:
            note = f"{case.name}: stale results, computed before the case or the code changed " \
                f"({_stale_text(stale)}); modalrub run {case.directory} brings them up to date"
            if data:  # stdout is the table
                print(f"modalrub: warning: {note}", file=sys.stderr)
        if map_csv:
            if "map" in s and "study" in s:
                maps.append((case, s))
            else:
                print(f"modalrub: {case.name}: no study map (run: modalrub run "
                      f"{case.directory} --set KEY=V1,V2 or a [study.grid])", file=sys.stderr)
                code = 1
            continue
        if as_csv:
            if "sweep" not in s:  # modes only (run --until rom): no rows to give
                print(f"modalrub: {case.name}: no sweep yet (run: modalrub run "
                      f"{case.directory})", file=sys.stderr)
                code = 1
                continue
            text = _sweep_csv(case.name, s)
            print(text if header else text.split("\n", 1)[1], end="")
            header = False
            continue
        k = case.model.nodal_diameter
        print(f"{case.name}: model {case.model.type}, N = {case.disk.n_blades}, k = {k}")
        if stale:
            print(f"  STALE: {_stale_text(stale)}: what follows was computed before that "
                  f"change; modalrub run {case.directory} brings it up to date")
        if springs:
            print(f"  {springs}")
        missing = [n for n, st in s.get("stages", {}).items() if st != "up to date"]
        if missing:
            print(f"  not up to date: {', '.join(missing)}")
        if "frequencies" in s:
            f = s["frequencies"]
            ks = sorted({int(x) for x in f["casing"]} | {int(x) for x in f["disk"]})
            print("  natural frequencies of the lowest pairs:")
            print("     k  casing (rad/s)     (Hz)  disk (rad/s)     (Hz)")
            for kk in ks:
                wc, wd = f["casing"].get(str(kk)), f["disk"].get(str(kk))
                print(f"  {kk:4d} {_fmt(wc, '14.2f', '             -')} "
                      f"{_fmt(None if wc is None else wc * _HZ, '8.2f', '       -')} "
                      f"{_fmt(wd, '13.2f', '            -')} "
                      f"{_fmt(None if wd is None else wd * _HZ, '8.2f', '       -')}")
            ct = s["critical_speed_analytic"]
            print(f"  omega_c = {s['omega_c']:.2f} rad/s ({s['omega_c'] * _HZ:.2f} Hz), "
                  f"omega_bd = {s['omega_bd']:.2f} rad/s ({s['omega_bd'] * _HZ:.2f} Hz)")
            print(f"  critical speed (omega_c + omega_bd)/k = {ct:.2f} rad/s "
                  f"({ct * _RPM:.0f} rpm)")
        if "basis" in s:
            b = s["basis"]
            cut = b.get("max_frequency")
            if cut is None:
                cut = ""
            elif b["name"] == "craig-bampton":
                cut = ", constraint modes only" if cut == 0 else \
                    f", fixed-interface modes up to {cut:g} rad/s"
            else:
                cut = f", modes up to {cut:g} rad/s"
            direct = s.get("verdicts", {}).get("route") == "direct"
            print(f"  basis: {b['name']} ({b['modes']} modes: {b['casing_modes']} casing, "
                  f"{b['disk_modes']} disk{cut})"
                  + ("; not integrated: the sweep is the full order's (verdicts, below)"
                     if direct else ""))
        if "sweep" in s:
            ran = s.get("run_settings")  # as computed (older summaries: not recorded)
            if ran is None and "simulate" in stale:
                print("  speed sweep (its contact settings were not recorded; the case's have "
                      "changed since):")
            else:
                ran = ran or {"method": case.contact.method, "friction": case.contact.friction}
                print(f"  speed sweep, contact method {ran['method']}, "
                      f"friction {ran['friction']:g}:")
            kicks = any("kick_low" in r for r in s["sweep"])
            shares = any(r.get("rub_share") is not None for r in s["sweep"])
            print("    Omega (rad/s)    (rpm)  motion             tail amplitude (mm)  "
                  "contact (% of steps)   rev" + ("  kick threshold (clearances)"
                                                  if kicks else "") +
                  ("  rubs at, of the kicks (95% interval)" if shares else "") +
                  "  confidence")
            for r in s["sweep"]:
                conf = r.get("confidence", "high")
                kick = f"  {kick_bracket(r.get('kick_low'), r.get('kick_high')):>27}" \
                    if kicks else ""
                if shares:
                    kick += f"  {ensemble_count(r.get('rub_share'), r.get('rub_members')):>36}"
                print(f"    {r['omega']:13.2f} {r['omega'] * _RPM:8.0f}  {r['motion']:<18} "
                      f"{1e3 * r.get('tail_amplitude', float('nan')):19.4g}  "
                      f"{100 * r['contact_fraction']:19.3f}%  "
                      f"{r.get('revolutions', float('nan')):5.0f}{kick}  "
                      f"{conf if conf == 'high' else 'low: ' + r.get('reason', '')}")
            rubbing = [r for r in s["sweep"] if r["motion"] != "damped" and r.get("gap_pattern")]
            if rubbing:
                print("  rubbing pattern by blade harmonic (nodal diameters round the disk) over "
                      "the tail, of the gaps; of the contact forces (0: every blade alike):")
                for r in rubbing:
                    print(f"    {r['omega']:13.2f}  {r['motion']:<10} gaps {r['gap_pattern']}; "
                          f"forces {r.get('force_pattern') or '-'}")
                energetic = [r for r in rubbing if r.get("energy_pattern")]
                if energetic:
                    print("  rubbing pattern by modal energy over the tail (structure, nodal "
                          "diameter, share of the total; disk in the rotating frame):")
                    for r in energetic:
                        print(f"    {r['omega']:13.2f}  {r['motion']:<10} "
                              f"{r['energy_pattern']}")
            _show_coincidences(s)
            _show_stress(s["sweep"], case)
            v = s.get("verdicts")
            name = s.get("basis", {}).get("name")
            if not v and name not in (None, "full"):  # a summary written before "route"
                v = {"route": "unchecked", "cheap": name,
                     "reason": "not checked against the full order"}
            if v:
                print(f"  verdicts: {verdict_source(v, len(s['sweep']))}")
            speeds = [r["omega"] for r in s["sweep"]]
            ct = s.get("critical_speed_analytic")
            if ct is not None and speeds and not min(speeds) <= ct <= max(speeds):
                print(f"  warning: the analytic critical speed {ct:.2f} rad/s lies outside the "
                      f"swept range {min(speeds):g} to {max(speeds):g} rad/s (study.speed_start, "
                      "study.speed_stop or study.speeds)")
            crit = s.get("critical_speed_numerical")
            print(f"  lowest swept speed not damped: "
                  f"{'none' if crit is None else f'{crit:.2f} rad/s ({crit * _RPM:.0f} rpm)'}")
        if "map" in s and "study" in s:
            _show_map(s)
            for line in _map_limits(s, case):
                print(f"  {line}")
        # the atlas's failing regions: as the sweep ran, or from the case's keys before it
        for line in s["warnings"] if "warnings" in s else \
                guard.warnings(guard.setup_of_case(case)):
            print(f"  {line}")
        ran = s.get("provenance")
        if ran:
            total = sum(st.get("seconds", 0.0) for st in ran.get("stages", {}).values())
            host = f" on {ran['host']}" if ran.get("host") else ""
            print(f"  computed by modalrub {ran.get('version') or '?'} "
                  f"(commit {ran.get('commit') or 'unknown'}){host}, summary written "
                  f"{ran.get('written', '?')}, stages {total:.1f} s")
        report = case.out / "report" / "index.html"
        if report.is_file() and s.get("stages", {}).get("report") == "up to date":
            print(f"  report: {report}" + (" (stale, as above)" if "report" in stale else ""))
    if maps:  # one header: the keys of every map, in the order met
        from modalrub.stages.study import map_csv

        keys = list(dict.fromkeys(k for _, s in maps for k in s["study"]["keys"]))
        for n, (case, s) in enumerate(maps):
            print(map_csv(case.name, s, header=n == 0, keys=keys), end="")
    return code


def _limits(rows, case) -> dict:
    """show --json's "limits": the limits applied and the warnings they give."""
    from contact.limits import linear_range_warnings

    lim = case.limits
    return {"yield_strength": lim.yields, "max_rotation": lim.max_rotation,
            "warnings": linear_range_warnings(rows, lim.yields, lim.max_rotation)}


def _show_coincidences(s: dict) -> None:
    """The structures' coincidences around the swept speeds (rom.coincidence), and each
    interacting zone's leading modal-energy groups (the shares summed over its speeds)."""
    from contact.energy import zone_leaders
    from contact.limits import speed_ranges
    from rom.coincidence import Coincidence

    found = [Coincidence(**{k: c[k] for k in _COINCIDENCE_KEYS})
             for c in s.get("coincidences", [])]
    if found:
        print("  coincidences of the structures' waves around the swept speeds (casing wave "
              "on a disk family; rom.coincidence):")
        for c in found:
            print(f"    {c.speed:13.2f}  {c.kind:<12} {c.label()}"
                  + ("" if c.first_order else " (aliased by the blade tips)"))
    rows = sorted(s["sweep"], key=lambda r: r["omega"])
    for zone, lead in zone_leaders([r["motion"] for r in rows],
                                   [r.get("tail_energy_nd") for r in rows]):
        speeds = speed_ranges([rows[i]["omega"] for i in zone], [True] * len(zone))
        print(f"  interacting zone {speeds}: led by " + ", ".join(
            f"{part} ND {nd} ({100 * share:.0f}%)" for part, nd, share in lead)
            + " of the tail's modal energy (mean share over its speeds)")


def _show_stress(rows, case) -> None:
    """The peak stress and rotation of each run and the warnings of the linear range
    (contact.limits)."""
    from contact.limits import linear_range_warnings, mpa

    if not any(r.get("max_stress_casing") is not None for r in rows):
        return
    y, turn = case.limits.yields, case.limits.max_rotation

    def cell(r, key, limit, show):
        v = r.get(key)
        return f"{'-' if v is None else show(v):>8}" + (
            " *" if v is not None and v > limit else "  ")

    def where(r, part):
        at, radius = r.get(f"max_stress_{part}_at"), r.get(f"max_stress_{part}_radius")
        mm = None if radius is None else 1e3 * radius
        return f"{_fmt(at, '5.0f', '    -')} {_fmt(mm, '4.0f', '   -')}"

    print(f"  von Mises stress (MPa; yield strength: casing {mpa(y['casing'])}, disk "
          f"{mpa(y['disk'])}, [limits]; * above it): the peak over each run, where (deg, mm; "
          "the casing's fixed frame, the disk's rotating one), and the peak over its tail:")
    print("    Omega (rad/s)    casing   deg    r    tail        disk   deg    r    tail")
    for r in rows:
        print(f"    {r['omega']:13.2f}  "
              + "  ".join(f"{cell(r, f'max_stress_{p}', y[p], mpa)} {where(r, p)} "
                          f"{cell(r, f'tail_stress_{p}', y[p], mpa)}" for p in ("casing", "disk")))
    if any(r.get("max_rotation_casing") is not None for r in rows):
        print(f"  rotation (mrad; limit {1e3 * turn:.0f}, limits.max_rotation; * above it): "
              "the peak over each run, where (deg), and the peak over its tail:")
        print("    Omega (rad/s)    casing   deg    tail        disk   deg    tail")
        milli = lambda v: f"{1e3 * v:.0f}"  # noqa: E731
        for r in rows:
            print(f"    {r['omega']:13.2f}  " + "  ".join(
                f"{cell(r, f'max_rotation_{p}', turn, milli)} "
                f"{_fmt(r.get(f'max_rotation_{p}_at'), '5.0f', '    -')} "
                f"{cell(r, f'tail_rotation_{p}', turn, milli)}" for p in ("casing", "disk")))
    for line in linear_range_warnings(rows, y, turn):
        print(f"  {line}")


def _combinations(s: dict) -> dict[str, list]:
    """A map summary's rows by combination of the grid's values, each named
    ("contact.friction = 0.5"), in the map's order."""
    from modalrub.schema import format_values

    keys = s["study"]["keys"]
    groups: dict[str, list] = {}
    for r in s["map"]:
        groups.setdefault(format_values((k, r[k]) for k in keys), []).append(r)
    return groups


def _map_limits(s: dict, case) -> list[str]:
    """The linear range over a map: each combination's warnings (contact.limits), named by
    its values."""
    from contact.limits import linear_range_warnings

    lim = case.limits
    return [line.replace("warning: ", f"warning: at {at}: ", 1)
            for at, runs in _combinations(s).items()
            for line in linear_range_warnings(sorted(runs, key=lambda r: r["omega"]),
                                              lim.yields, lim.max_rotation)]


def _show_map(s: dict) -> None:
    """The map in words: one line per combination of the grid's values, the intervals of
    each motion over the speeds, then what was computed against the full grid."""
    from modalrub.stages.study import motion_intervals

    info = s["study"]
    keys = info["keys"]
    how = (f"adaptive, intervals refined to {info['refine_tolerance']:g} "
           + {"critical": "Omega_ct"}.get(info["speed_unit"], info["speed_unit"])
           if info.get("adaptive") else "full grid")
    print(f"  map over {', '.join(keys)} ({info['combinations']} combinations, {how}):")
    for label, runs in _combinations(s).items():
        ct = runs[0].get("critical_speed_analytic")
        parts = [f"{m.replace('_', ' ')} {a:.1f}" + ("" if a == b else f"-{b:.1f}")
                 for m, a, b in motion_intervals(runs)]
        print(f"    {label}: " + ", ".join(parts) + " rad/s"
              + ("" if ct is None else f" (Omega_ct {ct:.1f})"))
    share = info["runs"] / max(info["equivalent_runs"], 1)
    print(f"  map points: {info['runs']} runs against {info['equivalent_runs']} of the "
          f"equivalent full grid ({share:.0%}); last run computed {info['computed']}, "
          f"{info['cached']} cached; {info['engine']}")
    if s.get("basis", {}).get("name") != "full":
        print("  verdicts: each point's own basis, unchecked against the full order "
              "(rom.basis = \"auto\" checks a case without a grid, not a map's points)")
    for line in info.get("warnings", []):  # the atlas's regions the combinations reach
        print(f"  {line}")
