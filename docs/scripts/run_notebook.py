"""Execute a notebook's code cells in order, in one namespace, and store what they print.

The project's notebooks (docs/examples/) are plain nbformat 4 JSON. This runs each code cell
as a script would (a cell's last expression is shown, as Jupyter shows it), collects its
standard output, its last expression's text and the matplotlib figures it leaves open (as
PNG), and with ``--write`` stores them as the cells' outputs, so that the notebook reads with
its results on any viewer. A cell that raises stops the run with the cell's number and the
error; nothing is written then.

    .venv/bin/python docs/scripts/run_notebook.py docs/examples/quickstart.ipynb \\
        [--cwd DIR] [--write]

``--cwd``: where the cells run (the derived cases a notebook writes go there; the notebook's
own folder by default).
"""

from __future__ import annotations

import argparse
import ast
import base64
import contextlib
import io
import json
import os
import sys
import time
from pathlib import Path


class CellError(RuntimeError):
    """A cell raised: its index (from 0 over all cells) and the error."""


def _source(cell: dict) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else src


def _figures() -> list[dict]:
    """The open matplotlib figures as display_data outputs (PNG), closed after."""
    if "matplotlib.pyplot" not in sys.modules:
        return []
    import matplotlib.pyplot as plt

    out = []
    for num in plt.get_fignums():
        buf = io.BytesIO()
        plt.figure(num).savefig(buf, format="png", dpi=80, bbox_inches="tight")
        out.append({"output_type": "display_data", "metadata": {},
                    "data": {"image/png": base64.b64encode(buf.getvalue()).decode("ascii"),
                             "text/plain": ["<Figure>"]}})
    plt.close("all")
    return out


def run_cell(code: str, namespace: dict) -> tuple[str, object]:
    """Run one cell's ``code`` in ``namespace``: (what it printed, its last expression's value
    or None)."""
    tree = ast.parse(code)
    last = None
    # a last expression is shown unless the cell ends with ";", as in Jupyter
    if tree.body and isinstance(tree.body[-1], ast.Expr) and \
            not code.rstrip().endswith(";"):
        last = ast.Expression(tree.body.pop().value)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(tree, "<cell>", "exec"), namespace)
        value = eval(compile(last, "<cell>", "eval"), namespace) if last is not None else None
    return buf.getvalue(), value


def run(path: str | Path, *, cwd: str | Path | None = None, write: bool = False) -> dict:
    """Execute the notebook at ``path`` with the working folder ``cwd`` (the notebook's own
    by default); returns the notebook with its outputs (written back with ``write``). Raises
    CellError naming the cell that failed."""
    import matplotlib

    matplotlib.use("Agg")
    path = Path(path).resolve()
    nb = json.loads(path.read_text())
    namespace: dict = {"__name__": "__main__"}
    here = Path.cwd()
    os.chdir(cwd or path.parent)
    count = 0
    try:
        for i, cell in enumerate(nb["cells"]):
            if cell["cell_type"] != "code":
                continue
            count += 1
            t0 = time.perf_counter()
            try:
                printed, value = run_cell(_source(cell), namespace)
            except Exception as err:
                raise CellError(f"{path.name}: cell {i} ({_source(cell).splitlines()[0]!r}) "
                                f"raised {type(err).__name__}: {err}") from err
            outputs = []
            if printed:
                outputs.append({"output_type": "stream", "name": "stdout",
                                "text": printed.splitlines(keepends=True)})
            outputs += _figures()
            if value is not None:
                outputs.append({"output_type": "execute_result", "execution_count": count,
                                "metadata": {}, "data": {"text/plain": repr(value)}})
            cell["outputs"], cell["execution_count"] = outputs, count
            print(f"cell {i}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    finally:
        os.chdir(here)
    if write:
        tmp = path.with_suffix(".ipynb.tmp")
        tmp.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")
        tmp.replace(path)
    return nb


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("notebook")
    p.add_argument("--cwd", default=None)
    p.add_argument("--write", action="store_true", help="store the outputs in the notebook")
    a = p.parse_args(argv)
    try:
        run(a.notebook, cwd=a.cwd, write=a.write)
    except CellError as err:
        print(f"run_notebook: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
