"""The validation set of docs/contact.md 2.7: the table there is what
docs/scripts/validation_set.py computes from the recorded runs (docs/data/reference-*.jsonl),
and the script's discriminating speeds and auto rule on hand-made sweeps."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "docs" / "scripts" / "validation_set.py"


def _script():
    spec = importlib.util.spec_from_file_location("validation_set", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_documented_table_is_the_one_the_recorded_runs_give():
    v = _script()
    res = v.analyse()
    assert len(res) == len(v.SWEEPS)  # every sweep's runs are recorded
    assert all(len(r["speeds"]) == 13 for r in res)
    assert v.tables(res) in (ROOT / "docs" / "contact.md").read_text()


def test_discriminating_speeds_and_auto_rule_by_hand():
    v = _script()
    ref = ["damped"] * 4 + ["sustained", "divergent"] + ["damped"] * 7
    # interacting at 4, 5 and their neighbours 3, 6
    assert v.discriminating(ref) == [3, 4, 5, 6]
    # a cheap model that misses 5 (damped there): 5 is a neighbour of its call at 4, so the
    # rule checks it, disagrees and takes the reference everywhere
    cheap = ["damped"] * 4 + ["sustained"] + ["damped"] * 8
    verdicts, sample, escalated = v.auto(ref, cheap)
    assert 5 in sample and escalated and verdicts == ref
    # a cheap model that agrees: not escalated, its own verdict where unchecked
    verdicts, sample, escalated = v.auto(ref, list(ref))
    assert not escalated and verdicts == ref and len(sample) < len(ref)


def test_documented_kick_ensembles_are_the_ones_the_recorded_runs_give():
    v = _script()
    text = (ROOT / "docs" / "contact.md").read_text()
    for name in v.ENSEMBLES.values():
        speeds, runs = v.ensemble(name)
        assert len(speeds) == 13 and all(len(runs[c][i]) == 9  # nine kicks
                                         for c in runs for i in range(13))
        assert v.ensemble_table(speeds, runs) in text
    assert v.ensemble_summary() in text
    # the earlier build's runs against these, as the prose says it (lines wrapped)
    assert v.build_changes() in " ".join(text.split())


def test_exact_homogeneity_test_against_fisher_and_by_hand():
    import pytest
    from scipy.stats import fisher_exact

    v = _script()
    # two groups: Fisher's exact test (scipy.stats.fisher_exact, two-sided)
    for a, b in ((0, 9), (2, 7), (3, 5), (4, 4), (1, 0)):
        _, ref = fisher_exact([[a, 9 - a], [b, 9 - b]])
        assert v.homogeneity([a, b], 9) == pytest.approx(ref, rel=1e-9)
    # three groups of 2 runs, 1 interacting in all: the tables (a, b, c) with a + b + c = 1
    # (3 of them, each C(2,1) / C(6,1) = 1/3) and none less probable: p = 1
    assert v.homogeneity([1, 0, 0], 2) == pytest.approx(1.0)
    # (2, 0, 0) of 2 each, total 2: P = 1/15 for each of (2,0,0), (0,2,0), (0,0,2) and
    # 4/15 for each of (1,1,0), (1,0,1), (0,1,1): p = 3/15
    assert v.homogeneity([2, 0, 0], 2) == pytest.approx(3 / 15)
    # the Wilson interval (contact.results.share_interval) of 0 of n starts at 0 and of n of
    # n ends at 1; of 9 of 27
    # it holds 1/3, 2 z sqrt(p q / n + z^2 / 4 n^2) / (1 + z^2 / n) wide: z = 1.96,
    # p = 1/3, n = 27: 2 x 1.96 x sqrt(0.008230 + 0.001317) / 1.14228 = 0.3353
    from contact.results import share_interval

    assert all(share_interval(0, n)[0] == 0.0 and share_interval(n, n)[1] == 1.0
               for n in range(1, 100))  # exactly, at every size (19 of 19 is not, by formula)
    lo, hi = share_interval(9, 27)
    assert lo < 1 / 3 < hi and hi - lo == pytest.approx(0.3353, abs=2e-4)
