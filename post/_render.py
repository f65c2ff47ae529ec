"""The rendering worker: ``python -m post._render`` reads one pickled job on stdin, renders
it with pyvista and writes the pickled result on stdout (see :mod:`post.shapes`)."""

import os
import sys

from post.shapes import _run_job


def main() -> int:
    job = sys.stdin.buffer.read()
    # keep the result channel clean: anything the libraries print goes to stderr
    result_fd = os.dup(1)
    os.dup2(2, 1)
    out = _run_job(job)
    with os.fdopen(result_fd, "wb") as fh:
        fh.write(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
