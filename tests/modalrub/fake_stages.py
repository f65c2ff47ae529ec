"""A four-stage pipeline of tiny stages for testing the driver on its own.

Each stage reads one case section and the previous stage's file and writes one text file;
every execution is logged to out/runs.log (not an output), so tests can see what ran.
With MODALRUB_TEST_HANG set, the third stage writes half its output and then waits, to be
killed.
"""

import os
import time
from pathlib import Path

from modalrub import driver
from modalrub.stages import Stage
from rom import atomic_path

_READS = {"modes": "disk", "rom": "contact", "simulate": "time", "report": "outputs"}
NAMES = tuple(_READS)


def _out(case, name):
    return case.out / f"{name}.txt"


def _make(index, name):
    def run(case, *, jobs=1, progress=False):
        case.out.mkdir(parents=True, exist_ok=True)
        with open(case.out / "runs.log", "a") as log:
            log.write(name + "\n")
        previous = _out(case, NAMES[index - 1]).read_text() if index else ""
        text = previous + f"{name}:{case.section_digest(_READS[name])}\n"
        with atomic_path(_out(case, name)) as tmp:
            with open(tmp, "w") as fh:
                fh.write(text[: len(text) // 2])
                fh.flush()
                if name == "simulate" and os.environ.get("MODALRUB_TEST_HANG"):
                    Path(os.environ["MODALRUB_TEST_HANG"]).write_text("started")
                    time.sleep(60)
                fh.write(text[len(text) // 2:])
        return {f"{name}_done": True}

    inputs = (lambda case: [_out(case, NAMES[index - 1])]) if index else (lambda case: [])
    return Stage(name=name, sections=(_READS[name],), packages=(), inputs=inputs,
                 outputs=lambda case: [_out(case, name)], run=run)


STAGES = [_make(i, n) for i, n in enumerate(NAMES)]


def install():
    """Make the driver see the fake pipeline (for a subprocess)."""
    driver.stages_for = lambda case: list(STAGES)


def runs(case):
    log = case.out / "runs.log"
    return log.read_text().split() if log.exists() else []


def states(case) -> dict:
    """{stage name: state} of a case, as the driver reports them."""
    from modalrub import driver

    return {s.name: s.state for s in driver.status(case)}
