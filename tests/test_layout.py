"""The project's modules stay small: none of its Python files is over 600 lines, but
post/plots.py (the plots, one function per figure)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 600
EXEMPT = ("post/plots.py",)


def python_files(root: Path) -> list[Path]:
    """The project's Python files under ``root`` (relative), outside hidden folders (.venv,
    .git), build output and caches."""
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        if not any(part.startswith(".") or part.endswith(".egg-info") or
                   part in ("build", "dist", "__pycache__") for part in rel.parts[:-1]):
            found.append(rel)
    return found


def oversized(root: Path, limit: int = LIMIT, exempt=EXEMPT) -> dict[str, int]:
    """{file: lines} of the files over ``limit`` lines (as ``wc -l`` counts them), but
    ``exempt``."""
    lines = {rel.as_posix(): len((root / rel).read_bytes().splitlines())
             for rel in python_files(root)}
    return {name: n for name, n in lines.items() if n > limit and name not in exempt}


def test_no_module_is_over_600_lines():
    files = python_files(ROOT)
    assert len(files) > 100 and Path("contact/results.py") in files  # the walk found them
    assert oversized(ROOT) == {}


def test_an_oversized_module_is_found(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "big.py").write_text("x = 1\n" * 601)
    (tmp_path / "pkg" / "fits.py").write_text("x = 1\n" * 600)
    (tmp_path / "post").mkdir()
    (tmp_path / "post" / "plots.py").write_text("x = 1\n" * 900)
    (tmp_path / ".venv").mkdir()
    (tmp_path / ".venv" / "site.py").write_text("x = 1\n" * 900)
    assert oversized(tmp_path) == {"pkg/big.py": 601}
