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
