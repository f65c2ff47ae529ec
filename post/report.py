"""The case report: one self-contained HTML page (images embedded as data URIs, no network);
the report stage also writes each image beside it, as PNG (or GIF) and, for the plots, SVG
(:meth:`ReportImage.files`), and the page links them.

:func:`build_report` only lays out what it is given: the figures are already rendered (PNG or
GIF bytes), the numbers already computed. The page holds the key results, the frequency table,
the sweep table, every figure and the case's parameters.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from contact import SweepResult
from contact.results import ensemble_count, kick_bracket, verdict_source
from post.plots import MOTION_COLORS

__all__ = ["Parameter", "ReportImage", "build_report", "history_speeds"]

_MIME = {"png": "image/png", "gif": "image/gif"}
_SAFE_KEY = re.compile(r"[A-Za-z0-9._-]+")


@dataclass(frozen=True)
class ReportImage:
    """One image of the report.

    group : the report section it belongs to (sections appear in first-seen order).
    title, caption : plain text.
    data : the encoded image (PNG or GIF bytes).
    kind : "png" or "gif".
    key : a short identifier, used as the element id (``fig-<key>``) and the files' name.
    svg : the same figure as SVG, when it is a drawing (the plots; not the 3D renders and
        their animations, which are raster images).
    """

    group: str
    key: str
    title: str
    caption: str
    data: bytes
    kind: str = "png"
    svg: bytes | None = None

    def __post_init__(self):
        if self.kind not in _MIME:
            raise ValueError(f"ReportImage {self.key!r}: kind must be one of {tuple(_MIME)}")
        if not self.data:
            raise ValueError(f"ReportImage {self.key!r}: no image data")
        if not _SAFE_KEY.fullmatch(self.key):
            raise ValueError(f"ReportImage {self.key!r}: a key is letters, digits, '.', '_' "
                             "and '-' (it names files)")

    def data_uri(self) -> str:
        return f"data:{_MIME[self.kind]};base64,{base64.b64encode(self.data).decode('ascii')}"

    def files(self) -> dict[str, bytes]:
        """{file name: bytes} of the image as files beside the page: ``fig-<key>.png`` (or
        ``.gif``), the bytes the page embeds, and ``fig-<key>.svg`` when there is an SVG."""
        out = {f"fig-{self.key}.{self.kind}": self.data}
        if self.svg:
            out[f"fig-{self.key}.svg"] = self.svg
        return out


@dataclass(frozen=True)
class Parameter:
    """One case key: section, name, value (as written), unit and meaning."""

    section: str
    name: str
    value: str
    unit: str
    doc: str


_CSS = """
body { font-family: Georgia, 'DejaVu Serif', serif; margin: 0 auto; max-width: 1180px;
       padding: 1em 2em 4em; color: #1d1d1d; background: #fff; line-height: 1.4; }
h1 { font-size: 1.7em; margin-bottom: 0.1em; }
h2 { border-bottom: 1px solid #bbb; padding-bottom: 0.15em; margin-top: 1.8em; }
.sub { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 0.6em 0 1em; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.7em; text-align: right; }
th { background: #f1f1f1; }
td.l, th.l { text-align: left; }
.keys td:first-child { text-align: left; }
.motion { display: inline-block; padding: 0 0.5em; border-radius: 0.6em; color: #fff;
          font-size: 0.9em; }
.note { background: #fff6dc; border-left: 4px solid #e69f00; padding: 0.5em 1em; }
figure { margin: 1.2em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #e3e3e3; }
figcaption { color: #444; font-size: 0.92em; max-width: 900px; }
.gifs { display: flex; flex-wrap: wrap; gap: 1.5em; }
nav a { margin-right: 1em; }
p.why { color: #333; font-style: italic; }
.files { white-space: nowrap; }
.files a { margin-left: 0.3em; }
"""


def _e(text) -> str:
    return html.escape(str(text))


def _fmt(value, digits: int = 2, none: str = "-") -> str:
    if value is None:
        return none
    return f"{value:.{digits}f}"


def _motion_badge(motion: str) -> str:
    color = MOTION_COLORS.get(motion, "#777")
    return f'<span class="motion" style="background:{color}">{_e(motion.replace("_", " "))}</span>'


def history_speeds(sweep: SweepResult, count: int, *,
                   critical_speed: float) -> list[tuple[int, str, str]]:
    """(index, tag, why) of up to ``count`` swept speeds worth a time-history plot, in order
    of increasing speed; ``why`` says what makes the speed interesting, ``tag`` in a word or
    two ("onset", "worst", "nearest Ωct", "contrast", "near Ωct"; several joined by "and").

    In order of priority, de-duplicated (a speed that is several of these says so once):

    1. the onset: the lowest speed whose motion is not damped (the simulated critical speed);
    2. the worst: the divergent speed whose amplitude grows fastest, or, when none diverges,
       the largest tail amplitude;
    3. the speed nearest ``critical_speed`` (rad/s, the analytic Omega_ct);

    then, while ``count`` allows, one speed of each motion class not shown yet (the nearest
    ``critical_speed``), then the remaining speeds nearest ``critical_speed``.
    """
    omega = np.asarray(sweep.omega, float)
    motion = list(sweep.motion)
    if count <= 0 or not len(omega):
        return []
    why: dict[int, list[tuple[str, str]]] = {}

    def pick(i: int, tag: str, reason: str) -> None:
        if i in why:
            why[i].append((tag, reason))
        elif len(why) < count:
            why[i] = [(tag, reason)]

    live = [i for i, m in enumerate(motion) if m != "damped"]
    if live:
        onset = min(live, key=lambda i: omega[i])
        pick(onset, "onset", f"onset: the lowest swept speed whose motion is not damped "
                    f"({motion[onset].replace('_', ' ')})")
    divergent = [i for i, m in enumerate(motion) if m == "divergent"]
    if divergent:
        worst = max(divergent, key=lambda i: (sweep.growth_rate[i], -omega[i]))
        pick(worst, "worst", f"worst: divergent, the fastest growth of the sweep's divergent runs "
                    f"({sweep.growth_rate[worst]:.3g} 1/s)")
    else:
        worst = max(range(len(omega)), key=lambda i: (sweep.tail_amplitude[i], -omega[i]))
        pick(worst, "worst", f"worst: the largest tail amplitude of the sweep "
                    f"({1e3 * sweep.tail_amplitude[worst]:.3g} mm)")
    distance = np.abs(omega - critical_speed)
    nearest = int(np.argmin(distance))
    pick(nearest, "nearest Ωct",
         f"nearest the analytic critical speed Ωct = {critical_speed:.2f} rad/s")
    for m in ("divergent", "sustained", "permanent_contact", "damped"):
        if m in (motion[i] for i in why):
            continue
        idx = [i for i, s in enumerate(motion) if s == m]
        if idx:
            pick(min(idx, key=lambda i: distance[i]), "contrast",
                 f"a {m.replace('_', ' ')} speed, for contrast (the one nearest Ωct)")
    for i in np.argsort(distance, kind="stable"):
        if int(i) not in why:
            pick(int(i), "near Ωct", "next nearest Ωct")
    return [(i, " and ".join(t for t, _ in why[i]), "; ".join(r for _, r in why[i]))
            for i in sorted(why, key=lambda i: omega[i])]


def _key_results(results: Mapping) -> str:
    rows = []
    k = results.get("nodal_diameter")
    wc, wb = results.get("omega_c"), results.get("omega_bd")

    def hz(w):
        return "" if w is None else f" ({w / (2 * np.pi):.2f} Hz)"

    rows.append(("model", _e(results.get("model", "-"))))
    if "basis" in results:
        rows.append(("reduced basis", _e(results["basis"])))
    rows.append(("nodal diameter k", _e(k if k is not None else "-")))
    if "n_blades" in results:
        rows.append(("number of blades N", _e(results["n_blades"])))
    rows.append(("casing frequency &omega;<sub>c</sub>", f"{_fmt(wc)} rad/s{hz(wc)}"))
    rows.append(("bladed-disk frequency &omega;<sub>bd</sub>", f"{_fmt(wb)} rad/s{hz(wb)}"))
    def rpm(w):
        return "" if w is None else f" ({w * 60 / (2 * np.pi):.0f} rpm)"

    ct = results.get("critical_speed_analytic")
    rows.append(("analytic critical speed &Omega;<sub>ct</sub> = (&omega;<sub>c</sub> + "
                 "&omega;<sub>bd</sub>) / k", f"{_fmt(ct)} rad/s{rpm(ct)}"))
    num = results.get("critical_speed_numerical")
    rows.append(("simulated critical speed",
                 f"{_fmt(num)} rad/s{rpm(num)}" if num is not None else "not determined"))
    body = "".join(f"<tr><td>{a}</td><td>{b}</td></tr>" for a, b in rows)
    return f'<table class="keys">{body}</table>'


def _frequency_table(frequencies: Mapping[str, Mapping[str, float]], k) -> str:
    casing, disk = frequencies.get("casing", {}), frequencies.get("disk", {})
    ks = sorted({int(x) for x in casing} | {int(x) for x in disk})
    head = ("<tr><th>k</th><th>casing (rad/s)</th><th>casing (Hz)</th>"
            "<th>bladed disk (rad/s)</th><th>bladed disk (Hz)</th></tr>")
    rows = []
    for kk in ks:
        c, d = casing.get(str(kk)), disk.get(str(kk))
        style = ' style="font-weight:bold;background:#eef4fb"' if kk == k else ""
        rows.append(f"<tr{style}><td>{kk}</td><td>{_fmt(c)}</td>"
                    f"<td>{_fmt(None if c is None else c / (2 * np.pi))}</td>"
                    f"<td>{_fmt(d)}</td><td>{_fmt(None if d is None else d / (2 * np.pi))}</td>"
                    "</tr>")
    return f"<table>{head}{''.join(rows)}</table>"


def _sweep_table(sweep: SweepResult) -> str:
    kicks = bool(np.isfinite(sweep.kick_low).any() or np.isfinite(sweep.kick_high).any())
    shares = bool((sweep.rub_members > 0).any())
    head = ("<tr><th>&Omega; (rad/s)</th><th>&Omega; (rpm)</th><th class='l'>motion</th>"
            "<th>tail amplitude (mm)</th><th>max casing amplitude (mm)</th>"
            "<th>max disk amplitude (mm)</th><th>contact fraction (%)</th>"
            "<th>growth rate (1/s)</th><th>revolutions run</th>"
            + ("<th>kick threshold (clearances)</th>" if kicks else "")
            + ("<th>rubs at, of the kicks (95% interval)</th>" if shares else "")
            + "<th class='l'>rubbing pattern: blade harmonics of the tail's gaps; of its "
              "contact forces</th><th class='l'>confidence</th></tr>")
    order = np.argsort(sweep.omega, kind="stable")
    rows = [f"<tr><td>{w:.2f}</td><td>{w * 60 / (2 * np.pi):.0f}</td>"
            f"<td class='l'>{_motion_badge(m)}</td><td>{1e3 * ta:.4g}</td>"
            f"<td>{1e3 * ac:.4g}</td><td>{1e3 * ad:.4g}</td><td>{100 * cf:.3g}</td>"
            f"<td>{g:.3g}</td><td>{rv:.4g}</td>"
            + (f"<td>{kick_bracket(kl, kh)}</td>" if kicks else "")
            + (f"<td>{ensemble_count(rs, rn)}</td>" if shares else "")
            + f"<td class='l'>{_e(gp + '; ' + fp) if gp else ''}</td>"
            + f"<td class='l'>{_e(c)}</td></tr>"
            for w, m, ta, ac, ad, cf, g, rv, kl, kh, rs, rn, gp, fp, c in zip(
                sweep.omega[order], [sweep.motion[i] for i in order],
                sweep.tail_amplitude[order], sweep.max_amplitude_casing[order],
                sweep.max_amplitude_disk[order], sweep.contact_fraction[order],
                sweep.growth_rate[order], sweep.revolutions[order], sweep.kick_low[order],
                sweep.kick_high[order], sweep.rub_share[order], sweep.rub_members[order],
                [sweep.gap_pattern[i] for i in order],
                [sweep.force_pattern[i] for i in order],
                [sweep.confidence[i] for i in order], strict=True)]
    v = sweep.info.get("verdicts")
    check = f"<p>Verdicts: {_e(verdict_source(v, len(sweep)))}.</p>" if v else ""
    kick = ("<p>Kick threshold: the bracket of the smallest starting kick (pulse reach, in "
            "clearances) that makes the speed interact, by bisection (study.kick = "
            "\"threshold\"); the verdict above is for the case's own kick.</p>"
            if kicks else "")
    return f"<table>{head}{''.join(rows)}</table>{check}{kick}"


def _parameters(parameters: Sequence[Parameter]) -> str:
    out = []
    for section in dict.fromkeys(p.section for p in parameters):
        rows = "".join(f"<tr><td class='l'><code>{_e(p.name)}</code></td><td>{_e(p.value)}</td>"
                       f"<td class='l'>{_e(p.unit)}</td><td class='l'>{_e(p.doc)}</td></tr>"
                       for p in parameters if p.section == section)
        out.append(f"<h3>[{_e(section)}]</h3><table><tr><th class='l'>key</th><th>value</th>"
                   f"<th class='l'>unit</th><th class='l'>meaning</th></tr>{rows}</table>")
    return "".join(out)


def _value(v) -> str:
    if isinstance(v, list | tuple) and v and all(isinstance(x, int | float) for x in v):
        return f"{min(v):.4g} to {max(v):.4g} ({len(v)} values)"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _provenance(provenance: Mapping[str, Mapping]) -> str:
    out = []
    for name, info in provenance.items():
        rows = "".join(f"<tr><td class='l'>{_e(k)}</td><td class='l'>{_e(_value(v))}</td></tr>"
                       for k, v in info.items())
        out.append(f"<h3>{_e(name)}</h3><table>{rows}</table>")
    return "".join(out)


def _image(img: ReportImage, links: bool = False) -> str:
    files = ""
    if links:  # the files beside the page, by relative links
        files = (' <span class="files">Files: ' + ", ".join(
            f'<a href="{_e(name)}">{_e(name.rsplit(".", 1)[1].upper())}</a>'
            for name in img.files()) + "</span>")
    return (f'<figure id="fig-{_e(img.key)}"><img src="{img.data_uri()}" alt="{_e(img.title)}">'
            f"<figcaption><b>{_e(img.title)}.</b> {_e(img.caption)}{files}</figcaption>"
            "</figure>")


def build_report(*, title: str, results: Mapping, images: Sequence[ReportImage],
                 parameters: Sequence[Parameter] = (), sweep: SweepResult | None = None,
                 provenance: Mapping[str, Mapping] | None = None,
                 notes: Sequence[str] = (), group_notes: Mapping[str, str] | None = None,
                 links: bool = False) -> str:
    """The report page as a string.

    Parameters
    ----------
    title : the case's name.
    results : "model", "nodal_diameter", "n_blades", "omega_c", "omega_bd",
        "critical_speed_analytic", "critical_speed_numerical" (None when unknown) and
        "frequencies" {"casing": {"k": rad/s}, "disk": {...}}; missing keys show as "-".
    images : the figures, grouped by ``ReportImage.group``; consecutive GIFs sit side by side.
    parameters : the case's keys.
    sweep : the speed sweep, or None when there is none (the page says so).
    provenance : {title: {key: value}}: how each result was obtained (the models'
        discretisation and solver, the sweep's settings); numeric lists show as a range.
    notes : remarks shown at the top (what is missing and why).
    group_notes : {group: text} shown under a group's heading (e.g. why a time history's
        speed was chosen).
    links : each caption links the image's files (:meth:`ReportImage.files`) by their names,
        for a page written beside them (the report stage writes them).
    """
    parts = [f"<h1>{_e(title)}</h1>",
             '<p class="sub">modalrub case report: bladed disk / casing modal interaction '
             "through blade-tip contact</p>"]
    groups = list(dict.fromkeys(i.group for i in images))
    nav = ['<a href="#results">results</a>', '<a href="#sweep">sweep</a>']
    nav += [f'<a href="#g{n}">{_e(g)}</a>' for n, g in enumerate(groups)]
    if provenance:
        nav.append('<a href="#provenance">models and runs</a>')
    nav.append('<a href="#parameters">parameters</a>')
    parts.append(f"<nav>{''.join(nav)}</nav>")
    parts += [f'<p class="note">{_e(n)}</p>' for n in notes]
    parts.append('<h2 id="results">Key results</h2>')
    parts.append(_key_results(results))
    parts.append("<h3>Frequencies by nodal diameter</h3>")
    parts.append(_frequency_table(results.get("frequencies", {}),
                                  results.get("nodal_diameter")))
    parts.append('<h2 id="sweep">Speed sweep</h2>')
    if sweep is None:
        parts.append('<p class="note" id="no-sweep">No speed sweep results for this case: the '
                     "simulate stage has not produced them, so the motion classes, the "
                     "simulated critical speed and the time histories are not shown.</p>")
    else:
        counts = {m: sweep.motion.count(m) for m in dict.fromkeys(sweep.motion)}
        parts.append("<p>" + ", ".join(f"{_motion_badge(m)} &times; {c}"
                                       for m, c in counts.items()) + "</p>")
        parts.append(_sweep_table(sweep))
    for n, group in enumerate(groups):
        parts.append(f'<h2 id="g{n}">{_e(group)}</h2>')
        if group_notes and group_notes.get(group):
            parts.append(f'<p class="why">{_e(group_notes[group])}</p>')
        members = [i for i in images if i.group == group]
        gifs = [i for i in members if i.kind == "gif"]
        parts += [_image(i, links) for i in members if i.kind != "gif"]
        if gifs:
            parts.append('<div class="gifs">' + "".join(_image(i, links) for i in gifs)
                         + "</div>")
    if provenance:
        parts.append('<h2 id="provenance">Models and runs</h2>')
        parts.append(_provenance(provenance))
    parts.append('<h2 id="parameters">Case parameters</h2>')
    parts.append(_parameters(parameters) if parameters else "<p>not given</p>")
    body = "\n".join(parts)
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{_e(title)}: modalrub report</title><style>{_CSS}</style></head>"
            f"<body>\n{body}\n</body></html>\n")
