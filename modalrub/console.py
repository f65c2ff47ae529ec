"""What a run prints on the terminal: the lines of the stages and the streams that prefix them.

A line as each stage starts (``  run  simulate``) and one as it ends, with its wall time
(``  done simulate (52.3 s)``, or ``  fail ...``, the failure's message on stderr), or
``  ok   simulate (up to date)`` (:func:`stage_line`, :class:`Reporter`, doit's reporter).
When several cases run, every line of a case starts with its name (:func:`prefixes`,
:func:`prefixed_output`), written a whole line at a time (:class:`Prefixed`) so that the lines
of cases run side by side do not mix.
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
import time
from collections.abc import Iterator

from doit.exceptions import TaskFailed
from doit.reporter import ConsoleReporter

__all__ = ["Prefixed", "Reporter", "prefixed_output", "prefixes", "stage_line"]


def _seconds(seconds: float) -> str:
    return f"{seconds:.1f} s" if seconds < 100 else f"{seconds:.0f} s"


def stage_line(word: str, name: str, note: str = "") -> str:
    """A stage's line: ``word`` (run, done, ok, fail) then its name and ``note``."""
    return f"  {word:<4} {name}{note}\n"


class Reporter(ConsoleReporter):
    """A line as each stage starts and one as it ends, with its wall time; a failing stage's
    message alone (stderr), without a traceback. Its ``failures`` hold what each failed task
    returned or raised (doit's ``BaseFail``)."""

    def __init__(self, outstream, options):
        super().__init__(outstream, options)
        self._started = {}

    def write(self, text):
        sys.stdout.write(text)  # the current stdout (doit binds the one of its import time)
        sys.stdout.flush()  # a line as it happens, also into a pipe or a CI log

    def _took(self, task) -> str:
        start = self._started.pop(task.name, None)
        return "" if start is None else f" ({_seconds(time.perf_counter() - start)})"

    def execute_task(self, task):
        self._started[task.name] = time.perf_counter()
        self.write(stage_line("run", task.name))

    def add_success(self, task):
        self.write(stage_line("done", task.name, self._took(task)))

    def skip_uptodate(self, task):
        self.write(stage_line("ok", task.name, " (up to date)"))

    def add_failure(self, task, fail):
        self.failures.append({"task": task, "exception": fail})
        if task.name in self._started:
            self.write(stage_line("fail", task.name, self._took(task)))
        message = fail.message if isinstance(fail, TaskFailed) else fail.get_msg()
        sys.stderr.write(f"modalrub: {message.strip()}\n")
        sys.stderr.flush()

    def complete_run(self):
        for msg in self.runtime_errors:
            sys.stderr.write(f"modalrub: {msg}\n")


class Prefixed(io.TextIOBase):
    """A text stream writing to ``stream`` with ``prefix`` at the start of every line.

    Whole lines are written at once (and flushed), so that the lines of processes sharing a
    terminal or a log do not mix within a line; a partial line waits for its end or a flush.
    """

    _LINES = re.compile(r"(?<=\n)|(?<=\r)(?!\n)")

    def __init__(self, stream, prefix: str):
        super().__init__()
        self._stream, self._prefix = stream, prefix
        self._start, self._pending = True, ""

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        for piece in self._LINES.split(text):
            if piece:
                self._pending += (self._prefix if self._start else "") + piece
                self._start = piece[-1] in "\n\r"
        cut = self._pending.rfind("\n") + 1
        if cut:
            self._stream.write(self._pending[:cut])
            self._stream.flush()
            self._pending = self._pending[cut:]
        return len(text)

    def flush(self) -> None:
        if getattr(self._stream, "closed", False):
            return  # the target was closed first (io's finaliser flushes the wrapper late)
        if self._pending:
            self._stream.write(self._pending)
            self._pending = ""
        self._stream.flush()

    def finish(self) -> None:
        """End a last partial line (the stream stays usable: a handler may hold it)."""
        if not self._start:
            self._pending += "\n"
            self._start = True
        self.flush()

    def isatty(self) -> bool:
        return self._stream.isatty()

    def fileno(self) -> int:
        return self._stream.fileno()

    @property
    def encoding(self):
        return getattr(self._stream, "encoding", "utf-8")


@contextlib.contextmanager
def prefixed_output(prefix: str) -> Iterator[None]:
    """sys.stdout and sys.stderr with ``prefix`` on every line for the block."""
    out, err = Prefixed(sys.stdout, prefix), Prefixed(sys.stderr, prefix)
    saved = sys.stdout, sys.stderr
    sys.stdout.flush()
    sys.stderr.flush()
    sys.stdout, sys.stderr = out, err
    try:
        yield
    finally:
        sys.stdout, sys.stderr = saved
        out.finish()
        err.finish()


def prefixes(names: list[str]) -> list[str]:
    """``name: `` of each case, padded to the longest name (the columns line up)."""
    width = max(len(n) for n in names)
    return [f"{n}:".ljust(width + 2) for n in names]
