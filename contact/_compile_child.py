"""The child process of contact._compile: compile the time loop for a pickled run, which
numba caches (``python -m contact._compile_child FILE``, FILE holding (interface, plan))."""

from __future__ import annotations

import pickle
import sys
from pathlib import Path


def main(argv=None) -> int:
    from contact.integrator import Integration

    (path,) = sys.argv[1:] if argv is None else argv
    face, plan = pickle.loads(Path(path).read_bytes())
    Integration(face, plan).advance(1)  # compiles the loop, which numba caches
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
