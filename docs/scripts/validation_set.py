"""The validation set: the default basis and `rom.basis = "auto"` against the full order.

Reads the runs that docs/scripts/reference_convergence.py recorded for the sweeps of SWEEPS
(docs/data/reference-*.jsonl: the full order, exact propagator at 800 steps per blade passage
on the paper's mesh, and the default Craig-Bampton basis, 13 speeds each, settled classes),
and for each sweep:

- the classes per speed of the reference and of the default;
- the default's damped / interacting agreement with the reference, at all speeds and at the
  discriminating ones (the reference interacts there, or a neighbour's class differs);
- what the "auto" rule would give on those same runs (contact.checked.check_sample: the
  reference at every speed the default calls interacting, its neighbours and every fourth
  other, the ends included; every speed when one of them disagrees), and the misses it lets
  through (the runs are deterministic: the rule applied to them is what `modalrub run` would
  give on the same settings).

Prints the markdown tables of docs/contact.md 2.7 and 2.8 (the kick ensemble of ENSEMBLE: the
paper's k = 4 sweep at five kicks in the reference's three discretisations and the default)
and draws docs/validation-set.png.

    .venv/bin/python docs/scripts/validation_set.py [--plot docs/validation-set.png]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from contact.checked import check_sample  # noqa: E402
from contact.results import share_interval  # noqa: E402

DATA = ROOT / "docs" / "data"
REFERENCE, DEFAULT = "full-exact-800", "default"
# (label, file): the default basis was chosen on N = 22, k = 2 to 4 at a kick of 2 clearances
# (section 2.4); every other sweep here is outside that chart
SWEEPS = [
    ("N22 k4, mu 0.1 (the default's chart)", "reference-n22-k4.jsonl"),
    ("N22 k4, mu 0.1, kick 3", "reference-n22-k4-reach3.jsonl"),
    ("N22 k4, mu 0", "reference-n22-k4-mu0.jsonl"),
    ("N22 k4, lean 0.5, mu 0.1", "reference-n22-k4-lean0.5.jsonl"),
    ("N22 k5, mu 0.1", "reference-n22-k5.jsonl"),
    ("N22 k5, mu 0.1, kick 4", "reference-n22-k5-reach4.jsonl"),
    ("N22 k3, mu 1", "reference-n22-k3-mu1.jsonl"),
    ("N24 k3, mu 1", "reference-n24-k3-mu1.jsonl"),
    ("N22 k3, mu 0.5", "reference-n22-k3-mu0.5.jsonl"),
    ("N22 k3, mu 0.5, kick 3", "reference-n22-k3-mu0.5-reach3.jsonl"),
    ("N22 k3, lean 0.8, kick 1.5", "reference-n22-k3-lean0.8-reach1.5.jsonl"),
    ("N24 k3, mu 0.1", "reference-n24-k3.jsonl"),
    ("N24 k3, mu 0.1, kick 3", "reference-n24-k3-reach3.jsonl"),
]
ABBREV = {"damped": "d", "sustained": "S", "divergent": "D", "permanent_contact": "P"}
COLOURS = {"damped": "#4daf4a", "sustained": "#ff7f00", "divergent": "#e41a1c",
           "permanent_contact": "#984ea3"}


def load(name: str, revolutions: float = 50.0):
    """(speeds, reference classes, default classes) of one sweep's recorded runs."""
    rows = [json.loads(line) for line in (DATA / name).read_text().splitlines()]
    by = {c: {r["omega"]: r["settled"] for r in rows
              if r["config"] == c and r["revolutions"] == revolutions} for c in
          (REFERENCE, DEFAULT)}
    speeds = sorted(set(by[REFERENCE]) & set(by[DEFAULT]))
    return speeds, [by[REFERENCE][w] for w in speeds], [by[DEFAULT][w] for w in speeds]


def interacting(motion: str) -> bool:
    return motion != "damped"


def discriminating(ref: list[str]) -> list[int]:
    """The speeds where the reference interacts or a neighbour's damped / interacting verdict
    differs from the speed's own."""
    n = len(ref)
    out = []
    for i in range(n):
        mine = interacting(ref[i])
        if mine or any(0 <= j < n and interacting(ref[j]) != mine for j in (i - 1, i + 1)):
            out.append(i)
    return out


def auto(ref: list[str], cheap: list[str]):
    """(verdicts, checked indices, escalated) of the auto rule (tolerance 0) on the runs."""
    sample = check_sample(cheap)
    escalated = any(interacting(ref[i]) != interacting(cheap[i]) for i in sample)
    verdicts = list(ref) if escalated else \
        [ref[i] if i in sample else cheap[i] for i in range(len(ref))]
    return verdicts, sample, escalated


def analyse():
    out = []
    for label, name in SWEEPS:
        if not (DATA / name).exists():
            continue
        speeds, ref, cheap = load(name)
        disc = discriminating(ref)
        verdicts, sample, escalated = auto(ref, cheap)
        agree = [interacting(a) == interacting(b) for a, b in zip(ref, cheap, strict=True)]
        agree_auto = [interacting(a) == interacting(b)
                      for a, b in zip(ref, verdicts, strict=True)]
        out.append({"label": label, "file": name, "speeds": speeds, "reference": ref,
                    "default": cheap, "auto": verdicts, "checked": len(sample),
                    "escalated": escalated, "discriminating": disc,
                    "agree": sum(agree), "agree_disc": sum(agree[i] for i in disc),
                    "agree_auto": sum(agree_auto),
                    "agree_auto_disc": sum(agree_auto[i] for i in disc),
                    "class_agree": sum(a == b for a, b in zip(ref, cheap, strict=True))})
    return out


def tables(res) -> str:
    lines = ["| sweep | reference | default | default: agree (all) | default: agree "
             "(discriminating) | auto: checked, escalated | auto: agree (discriminating) |",
             "|---|---|---|---|---|---|---|"]
    for r in res:
        n, nd = len(r["speeds"]), len(r["discriminating"])
        lines.append(
            f"| {r['label']} | {''.join(ABBREV[m] for m in r['reference'])} | "
            f"{''.join(ABBREV[m] for m in r['default'])} | {r['agree']}/{n} | "
            f"{r['agree_disc']}/{nd} | {r['checked']}, {'yes' if r['escalated'] else 'no'} | "
            f"{r['agree_auto_disc']}/{nd} |")
    tot = {k: sum(r[k] for r in res) for k in ("agree", "agree_disc", "agree_auto",
                                               "agree_auto_disc", "checked")}
    n = sum(len(r["speeds"]) for r in res)
    nd = sum(len(r["discriminating"]) for r in res)
    lines.append(f"| **{len(res)} sweeps** | | | **{tot['agree']}/{n}** | "
                 f"**{tot['agree_disc']}/{nd}** | {tot['checked']} checked, "
                 f"{sum(r['escalated'] for r in res)} escalated | "
                 f"**{tot['agree_auto_disc']}/{nd}** (all: {tot['agree_auto']}/{n}) |")
    return "\n".join(lines)


# the kick ensemble: nine kicks around each sweep's own (its derived pulse's reach times 0.9 to
# 1.1 by 0.025, excitation.pulse_reach: 1.8 to 2.2 clearances around the default 2), each in
# the reference's three discretisations and the default; one file per sweep (every row records
# its reach in "set"); the two first sweeps are those of 2.6, the others those of 2.7 that rub
ENSEMBLES = {"N22 k4": "ensemble-n22-k4.jsonl", "N22 k5": "ensemble-n22-k5.jsonl",
             "N22 k4, kick 3": "ensemble-n22-k4-kick3.jsonl",
             "N22 k4, mu 0": "ensemble-n22-k4-mu0.jsonl",
             "N22 k4, lean 0.5": "ensemble-n22-k4-lean0.5.jsonl",
             "N22 k5, kick 4": "ensemble-n22-k5-kick4.jsonl"}
ENSEMBLE_MODELS = {"full-exact-800": "paper mesh", "full-blade20-exact-800": "blade20",
                   "full-casing80-exact-800": "casing80", DEFAULT: "Craig-Bampton"}
# the same runs at five of the kicks made on an earlier build of the compiled loop (its
# round-off changed, nothing else): the 2-clearance runs of 2.6 and the other four kicks'
EARLIER_BUILD = {sweep: {reach: f"reference-n22-{sweep}{'' if reach == 2.0 else f'-reach{reach:g}'}"
                         ".jsonl" for reach in (1.8, 1.9, 2.0, 2.1, 2.2)}
                 for sweep in ("k4", "k5")}
LEVEL = 0.05  # the exact test's level: converged where one rub probability is not rejected


def ensemble(name: str, models=None, kicks=None):
    """(speeds, {model: [the classes at each of ``kicks`` (every reach the file holds, in
    ascending order, by default), per speed]}) of one sweep's file of ENSEMBLES, for the
    configurations ``models`` (ENSEMBLE_MODELS)."""
    models = models or ENSEMBLE_MODELS
    cell = {}
    for line in (DATA / name).read_text().splitlines():
        r = json.loads(line)
        if r["config"] in models and r["revolutions"] == 50.0:
            cell[(r["config"], r["omega"], r["set"]["excitation.pulse_reach"])] = r["settled"]
    speeds = sorted({w for (_, w, _) in cell})
    kicks = kicks or sorted({k for (_, _, k) in cell})
    return speeds, {c: [[cell[(c, w, k)] for k in kicks] for w in speeds] for c in models}


def homogeneity(counts: list[int], n: int) -> float:
    """p-value of the exact test (Freeman-Halton: Fisher's test of a k x 2 table) that the
    groups' ``counts`` of ``n`` runs each come from one probability: the conditional
    probability, given the total, of the tables no more probable than the one observed."""
    from math import comb

    total, k = sum(counts), len(counts)

    def prob(c):
        out = 1.0
        for x in c:
            out *= comb(n, x)
        return out / comb(n * k, total)

    def tables(k, left):
        if k == 1:
            if left <= n:
                yield (left,)
            return
        for x in range(min(n, left) + 1):
            for rest in tables(k - 1, left - x):
                yield (x, *rest)

    p_obs = prob(counts)
    return min(1.0, sum(p for c in tables(k, total) if (p := prob(c)) <= p_obs * (1 + 1e-7)))


def ensemble_analysis(speeds, runs, models=None):
    """Per speed: the count that interacts per model, the reference's spread, the exact test
    across the reference's discretisations (converged where p >= LEVEL), the pooled share
    with its Wilson interval, and the default's count against the pooled reference (Fisher's
    exact test, scipy.stats.fisher_exact)."""
    from scipy.stats import fisher_exact

    models = models or ENSEMBLE_MODELS
    refs = [c for c in models if c != DEFAULT]
    out = []
    for i, w in enumerate(speeds):
        n = len(runs[refs[0]][i])
        count = {c: sum(interacting(m) for m in runs[c][i]) for c in models}
        ref = [count[c] for c in refs]
        pooled = sum(ref)
        p = homogeneity(ref, n)
        d = count[DEFAULT]
        _, p_default = fisher_exact([[d, n - d], [pooled, n * len(refs) - pooled]])
        low, high = share_interval(pooled, n * len(refs))
        call = "never" if pooled == 0 else "always" if pooled == n * len(refs) else \
            "mostly" if low > 0.5 else "rarely" if high < 0.5 else "about half"
        out.append({"omega": w, "n": n, "count": count, "spread": (min(ref), max(ref)),
                    "p": p, "converged": p >= LEVEL, "pooled": pooled,
                    "share": pooled / (n * len(refs)), "interval": (low, high), "call": call,
                    "p_default": p_default, "default_agrees": p_default >= LEVEL})
    return out


def ensemble_table(speeds, runs, models=None) -> str:
    """Markdown: per speed and model, the classes at the kicks (ascending) and the count that
    interacts; the reference's spread, the exact test's p across its three discretisations
    and whether it is converged (p >= LEVEL); the pooled share with its 95% interval and what
    it says (never, rarely: the interval below 1/2, about half, mostly: above, always);
    Craig-Bampton's p against it."""
    models = models or ENSEMBLE_MODELS
    head = ("| Omega (rad/s) | " + " | ".join(models.values()) +
            " | reference spread | p, one probability | converged | reference share (95%) |"
            " rubs | Craig-Bampton: p against it |")
    lines = [head, "|---|" + "---|" * (len(models) + 6)]
    for i, a in enumerate(ensemble_analysis(speeds, runs, models)):
        n, (lo, hi) = a["n"], a["spread"]
        cells = [f"{''.join(ABBREV[m] for m in runs[c][i])} ({a['count'][c]}/{n})"
                 for c in models]
        lo_i, hi_i = a["interval"]
        lines.append(f"| {a['omega']:g} | " + " | ".join(cells) + f" | {lo}-{hi} | "
                     f"{_p(a['p'])} | {'yes' if a['converged'] else '**no**'} | "
                     f"{a['share']:.2f} ({lo_i:.2f}-{hi_i:.2f}) | {a['call']} | "
                     f"{_p(a['p_default'])}"
                     f"{'' if a['default_agrees'] else ' **differs**'} |")
    return "\n".join(lines)


def _p(p: float) -> str:
    """A p-value: two decimals, three below 0.1 (0.048, not 0.05, next to the 5% level)."""
    return f"{p:.3f}" if p < 0.1 else f"{p:.2f}"


def ensemble_summary() -> str:
    """The counts over the sweeps of ENSEMBLES: converged speeds (the exact test, and a spread
    of at most two runs of nine), Craig-Bampton inside the reference's uncertainty."""
    res = [a for name in ENSEMBLES.values() for a in ensemble_analysis(*ensemble(name))]
    conv = [a for a in res if a["converged"]]
    tight = sum(a["spread"][1] - a["spread"][0] <= 2 for a in res)
    agree = sum(a["default_agrees"] for a in conv)
    return (f"converged (one probability not rejected at p >= {LEVEL:g}) at {len(conv)} of "
            f"{len(res)} speeds; a spread of at most 2 of 9 at {tight} of {len(res)}; "
            f"Craig-Bampton not distinguished from the converged reference at {agree} of "
            f"{len(conv)}")


def build_changes() -> str:
    """The runs of EARLIER_BUILD against the same runs in ENSEMBLES: how many classes changed
    between sustained and divergent, and between damped and interacting."""
    total = swapped = flipped = 0
    for sweep, files in EARLIER_BUILD.items():
        speeds, now = ensemble(ENSEMBLES[f"N22 {sweep}"], kicks=list(files))
        for j, name in enumerate(files.values()):
            before = {(r["config"], r["omega"]): r["settled"] for r in
                      map(json.loads, (DATA / name).read_text().splitlines())}
            for c in ENSEMBLE_MODELS:
                for i, w in enumerate(speeds):
                    a, b = before[(c, w)], now[c][i][j]
                    total += 1
                    flipped += interacting(a) != interacting(b)
                    swapped += a != b and interacting(a) == interacting(b)
    return (f"of the {total} runs in both, {swapped} changed between sustained and divergent "
            f"and {flipped} between damped and interacting")


def plot(res, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(9.5, 0.62 * len(res) + 1.4), dpi=120)
    rows = ("reference", "default", "auto")
    for s, r in enumerate(res):
        y0 = s * 4
        for k, key in enumerate(rows):
            for i, m in enumerate(r[key]):
                ax.add_patch(plt.Rectangle((i, -(y0 + k)), 0.92, 0.85,
                                           color=COLOURS[m], lw=0))
                if key != "reference" and interacting(m) != interacting(r["reference"][i]):
                    ax.text(i + 0.46, -(y0 + k) + 0.42, "x", ha="center", va="center",
                            fontsize=8, color="black", weight="bold")
        nd = len(r["discriminating"])
        ax.text(-0.3, -(y0 + 1) + 0.42,
                f"{r['label']}   default {r['agree_disc']}/{nd}, auto "
                f"{r['agree_auto_disc']}/{nd}", ha="right", va="center", fontsize=7.5)
        for k, key in enumerate(rows):
            ax.text(13.2, -(y0 + k) + 0.42, key, va="center", fontsize=6.5, color="0.35")
    ax.set_xlim(-11.5, 15.2)
    ax.set_ylim(-4 * len(res) + 0.5, 1.2)
    ax.set_xticks([i + 0.46 for i in range(13)])
    ax.set_xticklabels([f"{0.85 + 0.025 * i:g}" for i in range(13)], fontsize=6.5)
    ax.xaxis.tick_top()
    ax.set_yticks([])
    for side in ("left", "right", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_title("validation set: damped / interacting against the full order, by sweep "
                 "(x: a miss; columns: Omega / Omega_ct,\nexcept the first two sweeps: "
                 "305-360 and 385 rad/s; counts on the discriminating speeds)", fontsize=8)
    ax.legend(handles=[Patch(color=c, label=m.replace("_", " ")) for m, c in COLOURS.items()],
              loc="lower left", fontsize=7, ncol=4, frameon=False,
              bbox_to_anchor=(0.45, -0.06))
    fig.tight_layout()
    fig.savefig(path)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--plot", default=str(ROOT / "docs" / "validation-set.png"))
    a = p.parse_args(argv)
    res = analyse()
    print(tables(res))
    print()
    for label, name in ENSEMBLES.items():
        print()
        print(f"{label}:")
        print(ensemble_table(*ensemble(name)))
    print()
    print(ensemble_summary())
    print(build_changes())
    plot(res, Path(a.plot))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
