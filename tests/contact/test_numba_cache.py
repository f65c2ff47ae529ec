"""The kernels' compile cache is keyed by every source of the package (contact/_numba_cache.py):
numba keys a cached function by its own file only, and would load an ``integrate`` compiled
with the old ``fields.py`` or ``laws.py`` inlined."""

import shutil
from pathlib import Path

import contact
from contact import _numba_cache as nc


def test_a_change_to_any_kernel_source_is_a_new_cache(tmp_path, monkeypatch):
    src = tmp_path / "contact"
    shutil.copytree(Path(contact.__file__).parent, src,
                    ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(nc, "_SOURCE", src)
    import numba.core.config
    monkeypatch.setattr(numba.core.config, "CACHE_DIR", numba.core.config.CACHE_DIR)  # restored
    before = nc.source_digest()
    assert before == nc.source_digest()  # a function of the sources
    (src / "laws.py").write_text((src / "laws.py").read_text() + "\n# a callee's change\n")
    after = nc.source_digest()
    assert after != before

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    chosen = Path(nc.use_writable_numba_cache())
    assert chosen.name == "modalrub-" + after and chosen.parent.is_relative_to(src)
    # a process started with this environment (a worker) keeps the same directory
    assert nc.use_writable_numba_cache() == str(chosen)
    # another version's cache under our base is pruned, a user's base is only appended to
    stale = chosen.parent / ("modalrub-" + before)
    stale.mkdir()
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    nc.use_writable_numba_cache()
    assert not stale.exists()
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert nc.use_writable_numba_cache() == str(tmp_path / "mine" / ("modalrub-" + after))
    # a parent process of other sources exported its own version's directory: its sibling
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine" / ("modalrub-" + before)))
    assert nc.use_writable_numba_cache() == str(tmp_path / "mine" / ("modalrub-" + after))


def test_every_process_runs_the_cached_loop(tmp_path):
    # numba's compiled loop differs at round-off from the same loop loaded from its cache, so
    # the first process compiles it in a child (contact._compile) and loads it like every
    # later one: with an empty cache, the process's own loop is a cache hit, not a compile
    import os
    import subprocess
    import sys
    script = (
        "import numpy as np\n"
        "from contact import kernel\n"
        "from contact.integrator import simulate\n"
        "from contact.plan import make_plan\n"
        "from rom import reduced_interface\n"
        "from tests.rom.synthetic import casing_modes, disk_modes\n"
        "face = reduced_interface(disk_modes(), casing_modes())\n"
        "plan = make_plan(face, speed=340.0, clearance=0.01, friction=0.3, method='lagrange',"
        " step=1e-5, duration=0.01, output_rate=1e4, pulse_amplitude=0.0,"
        " pulse_duration=1e-4, divergence_amplitude=0.05,"
        " initial_velocity=np.array([0.0, 0.0, 20.0, 5.0]))\n"
        "run = simulate(face, plan)\n"
        "s = kernel.integrate.stats\n"
        "print(sum(s.cache_hits.values()), sum(s.cache_misses.values()),"
        " run.q[-1].tobytes().hex())\n")
    root = Path(contact.__file__).resolve().parents[1]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(root))
    env.pop("MODALRUB_COMPILING", None)
    runs = [subprocess.run([sys.executable, "-c", script], env=env, cwd=root, check=True,
                           capture_output=True, text=True, timeout=900).stdout.split()
            for _ in range(2)]
    for hits, misses, _ in runs:
        assert (int(hits), int(misses)) == (1, 0)
    assert runs[0][2] == runs[1][2]  # the same loop: the same run, bit for bit
    assert list(tmp_path.rglob("kernel.integrate-*.nbi"))


def test_no_child_without_the_jit(monkeypatch):
    # with numba's JIT disabled the loop is a plain function (no overloads): nothing to
    # compile, no child started
    import subprocess

    from contact import _compile, kernel

    def plain(*args):
        return args

    monkeypatch.setattr(kernel, "integrate", plain)
    monkeypatch.setattr(subprocess, "run", lambda *a, **k: (_ for _ in ()).throw(
        AssertionError("a child was started")))
    _compile.ensure_cached(None, None, ())
