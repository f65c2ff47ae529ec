"""Compile the time loop in a child process, so that every run executes numba's cached code.

numba's machine code for :func:`contact.kernel.integrate` differs at round-off between the
process that compiles it and every process that loads it from the cache afterwards (measured:
the default case's full order gives another tail amplitude at 325 rad/s, and other classes at
340 and 380 rad/s, where its verdicts are chaotic). A sweep's first run and its reruns would
then disagree, and so would a run on a fresh checkout and the documented one. So, before a
process first integrates and when the cache holds no compiled loop, :func:`ensure_cached`
compiles it in a child process (``python -m contact._compile FILE``, on the run's own
interface and plan, so that the argument types are the run's); the parent then loads it from
the cache, like every later process. Where the child cannot run or the cache cannot be
written, the parent compiles the loop itself, as numba does by default.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path

__all__ = ["ensure_cached"]

_CHILD = "MODALRUB_COMPILING"  # set in the child: it compiles, it does not spawn another


def _index(dispatcher) -> Path | None:
    """The cache index file of ``dispatcher`` (numba's FunctionCache), None if not known."""
    cache_file = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    path = getattr(cache_file, "_index_path", None)
    return Path(path) if path else None


def ensure_cached(face, plan) -> None:
    """Compile :func:`contact.kernel.integrate` in a child process for ``face`` and ``plan``
    when this process has not compiled or loaded it yet and numba's cache has no index for
    it (module docstring)."""
    from contact import kernel

    index = _index(kernel.integrate)
    if kernel.integrate.overloads or os.environ.get(_CHILD) or index is None or \
            index.exists():
        return
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, **{_CHILD: "1"})
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(root), env.get("PYTHONPATH")]))
    with tempfile.TemporaryDirectory(prefix="modalrub-compile-") as tmp:
        path = Path(tmp) / "run.pickle"
        try:
            path.write_bytes(pickle.dumps((face, plan)))
            subprocess.run([sys.executable, "-m", "contact._compile", str(path)], env=env,
                           stdin=subprocess.DEVNULL, capture_output=True, timeout=900,
                           check=False)
        except (OSError, subprocess.SubprocessError, pickle.PicklingError):
            return  # the parent compiles it


def main(argv=None) -> int:
    from contact.integrator import Integration

    (path,) = sys.argv[1:] if argv is None else argv
    face, plan = pickle.loads(Path(path).read_bytes())
    Integration(face, plan).advance(1)  # compiles the loop, which numba caches
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
