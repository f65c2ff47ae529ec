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


def test_documented_kick_ensemble_is_the_one_the_recorded_runs_give():
    v = _script()
    speeds, runs = v.ensemble()
    assert len(speeds) == 13 and all(len(runs[c][i]) == len(v.ENSEMBLE)
                                     for c in runs for i in range(13))
    assert v.ensemble_table(speeds, runs) in (ROOT / "docs" / "contact.md").read_text()
    assert v._outside(3, 1, 2) == "+1" and v._outside(0, 1, 2) == "-1" and \
        v._outside(2, 2, 2) == "0"


def test_documented_k5_kick_ensemble_is_the_one_the_recorded_runs_give():
    v = _script()
    speeds, runs = v.ensemble(v.ENSEMBLE_K5, v.ENSEMBLE_K5_MODELS)
    assert len(speeds) == 13
    table = v.ensemble_table(speeds, runs, v.ENSEMBLE_K5_MODELS)
    text = (ROOT / "docs" / "contact.md").read_text()
    assert table.replace("\n", "\n  ") in text
