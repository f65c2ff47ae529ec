"""Compile the time loop in a child process, so that every run executes numba's cached code.

numba's machine code for :func:`contact.kernel.integrate` differs at round-off between the
process that compiles it and every process that loads it from the cache afterwards (measured:
the default case's full order gives another tail amplitude at 325 rad/s, and other classes at
340 and 380 rad/s, where its verdicts are chaotic). A sweep's first run and its reruns would
then disagree, and so would a run on a fresh checkout and the documented one. So, before a
process first integrates and when the cache holds no compiled loop, :func:`ensure_cached`
compiles it in a child process (``python -m contact._compile_child FILE``, on the run's own
interface and plan, so that the argument types are the run's); the parent then loads it from
the cache, like every later process. Where the child cannot run or the cache cannot be
written, the parent compiles the loop itself, as numba does by default, and says so on
stderr. With numba's JIT disabled (NUMBA_DISABLE_JIT) nothing is compiled.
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


def _cached(dispatcher, args) -> bool:
    """Whether numba's cache holds ``dispatcher`` compiled for ``args``'s types."""
    from numba import typeof

    try:
        sig = tuple(typeof(a) for a in args)
        return dispatcher._cache.load_overload(sig, dispatcher.targetctx) is not None
    except Exception:  # noqa: BLE001 - a private API: unknown means "let numba decide"
        return True


def ensure_cached(face, plan, args) -> None:
    """Compile :func:`contact.kernel.integrate` for the arguments ``args`` (the loop's groups)
    in a child process, on ``face`` and ``plan``, when this process has not compiled or
    loaded it yet and numba's cache does not hold it for their types (module docstring)."""
    from contact import kernel

    loop = kernel.integrate
    if getattr(loop, "overloads", None) is None or loop.overloads or os.environ.get(_CHILD) \
            or _cached(loop, args):
        return  # JIT disabled, already in this process, in a child, or cached
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, **{_CHILD: "1"})
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(root), env.get("PYTHONPATH")]))
    with tempfile.TemporaryDirectory(prefix="modalrub-compile-") as tmp:
        path = Path(tmp) / "run.pickle"
        try:
            path.write_bytes(pickle.dumps((face, plan)))
            done = subprocess.run([sys.executable, "-m", "contact._compile_child", str(path)],
                                  env=env, cwd=root, stdin=subprocess.DEVNULL,
                                  capture_output=True, text=True, timeout=900, check=False)
        except Exception as err:  # noqa: BLE001 - the parent compiles it (numba's default)
            _warn(f"{type(err).__name__}: {err}")
            return
    if done.returncode != 0 or not _cached(loop, args):
        tail = (done.stderr or "").strip().splitlines()[-1:] or ["no cache entry written"]
        _warn(tail[0])


def _warn(why: str) -> None:
    print(f"modalrub: the time loop is compiled in this process ({why[:200]}): its round-off "
          "may differ from the cached loop's (docs/contact.md 5)", file=sys.stderr)
