"""docs/examples/quickstart.ipynb runs from a clean clone: every cell, in order, in a fresh
folder (docs/scripts/run_notebook.py), and gives what its text says it gives."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "docs" / "examples" / "quickstart.ipynb"


def _runner():
    spec = importlib.util.spec_from_file_location("run_notebook",
                                                  ROOT / "docs" / "scripts" / "run_notebook.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_the_quickstart_notebook_runs_and_gives_a_sweep_two_figures_and_a_map(tmp_path):
    from contact import MOTIONS

    nb = _runner().run(NOTEBOOK, cwd=tmp_path)
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert [c["execution_count"] for c in code] == list(range(1, len(code) + 1))
    text = "".join("".join(o["text"]) for c in code for o in c["outputs"]
                   if o["output_type"] == "stream")
    rows = [line.split() for line in text.splitlines() if "rad/s  " in line
            and "tail" in line]
    assert [float(r[0]) for r in rows] == [320.0, 330.0, 340.0, 350.0]
    assert all(r[2] in MOTIONS for r in rows)
    points = [line.split() for line in text.splitlines() if line.startswith("mu = ")]
    assert sorted((p[2], p[3]) for p in points) == [("0", "330.0"), ("0", "340.0"),
                                                   ("0.5", "330.0"), ("0.5", "340.0")]
    assert all(p[-1] in MOTIONS for p in points)
    figures = [o for c in code for o in c["outputs"] if o["output_type"] == "display_data"]
    assert len(figures) == 2 and all(f["data"]["image/png"] for f in figures)
    # the derived cases are where the notebook says, and the command line reads them
    assert (tmp_path / "quickstart-cases" / "sweep" / "case.toml").is_file()
    assert (tmp_path / "quickstart-cases" / "friction" / "out" / "summary.json").is_file()


def test_a_failing_cell_is_named_and_nothing_is_written(tmp_path):
    import json

    nb = {"cells": [{"cell_type": "code", "metadata": {}, "execution_count": None,
                     "outputs": [], "source": ["x = 1\n"]},
                    {"cell_type": "code", "metadata": {}, "execution_count": None,
                     "outputs": [], "source": ["y = x / 0\n"]}],
          "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    path = tmp_path / "bad.ipynb"
    path.write_text(json.dumps(nb))
    run = _runner()
    with pytest.raises(run.CellError, match=r"bad.ipynb: cell 1 \('y = x / 0'\) raised "
                                            "ZeroDivisionError"):
        run.run(path, cwd=tmp_path, write=True)
    assert json.loads(path.read_text()) == nb
    # a cell's last expression is its shown value, and what it prints is kept
    assert run.run_cell("print('a')\n1 + 1", {}) == ("a\n", 2)
    assert run.run_cell("1 + 1;", {}) == ("", None)
