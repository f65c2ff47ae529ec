"""No import cycles among the project's modules.

Every ``import`` and ``from ... import`` statement of a module counts; ``from pkg import name``
is an import of the module ``pkg.name`` when there is one, else of ``pkg``. The implicit
import of a parent package (``import a.b`` runs ``a/__init__.py``) is not counted.

Two graphs: the imports a module runs when it is imported (at its top level, including those
inside ``if``, ``try``, ``with`` and class bodies), whose cycle would make the import order
matter or fail with a partly initialised module; and those together with the deferred ones
(inside a function), whose cycle still ties the two modules together. The project has no
cycle in either.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("modalrub", "contact", "rom", "beam", "fem", "meshing", "post")
_FUNCTIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)


def modules(root: Path, packages) -> dict[str, Path]:
    """{dotted module name: file} of the packages under ``root``."""
    found = {}
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


def _statements(node: ast.AST, deferred: bool = False):
    """(import statement, deferred) for each import under ``node``: deferred when it sits in
    a function (it runs when the function is called, not when the module is imported)."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.Import | ast.ImportFrom):
            yield child, deferred
        yield from _statements(child, deferred or isinstance(child, _FUNCTIONS))


def imports(name: str, path: Path, known) -> tuple[set[str], set[str]]:
    """(at import time, deferred): the project modules the module ``name`` (file ``path``)
    imports at its top level, and those it imports only inside functions."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    now, later = set(), set()
    for node, deferred in _statements(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                       for a in node.names]
        (later if deferred else now).update(t for t in targets if t in known and t != name)
    return now, later - now


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


def import_graph(root: Path, packages, *, deferred: bool = True) -> dict[str, set[str]]:
    """{module: the project modules it imports}: at import time, and with ``deferred`` also
    inside its functions."""
    known = modules(root, packages)
    graph = {}
    for name, path in known.items():
        now, later = imports(name, path, known)
        graph[name] = now | later if deferred else now
    return graph


def test_the_project_has_no_import_cycle_at_import_time():
    graph = import_graph(ROOT, PACKAGES, deferred=False)
    assert len(graph) > 40  # the walk found the project
    assert cycles(graph) == []


def test_the_project_has_no_import_cycle_through_deferred_imports():
    graph = import_graph(ROOT, PACKAGES)
    assert sum(map(len, graph.values())) > sum(
        map(len, import_graph(ROOT, PACKAGES, deferred=False).values()))  # some are deferred
    assert cycles(graph) == []


def test_an_import_time_cycle_is_found(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from pkg import b\n")
    (pkg / "b.py").write_text("try:\n    import pkg.c\nexcept ImportError:\n    pass\n")
    (pkg / "c.py").write_text("if True:\n    from .a import x\n")
    for deferred in (False, True):
        assert cycles(import_graph(tmp_path, ["pkg"], deferred=deferred)) == [
            ["pkg.a", "pkg.b", "pkg.c"]]


def test_a_deferred_import_cycle_is_found(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from pkg.sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("def f():\n    from .c import g\n")
    (pkg / "sub" / "c.py").write_text("from .. import a\nimport pkg.sub\n")
    known = modules(tmp_path, ["pkg"])
    assert imports("pkg.sub.c", known["pkg.sub.c"], known) == ({"pkg.a", "pkg.sub"}, set())
    assert imports("pkg.sub.b", known["pkg.sub.b"], known) == (set(), {"pkg.sub.c"})
    assert cycles(import_graph(tmp_path, ["pkg"], deferred=False)) == []
    assert cycles(import_graph(tmp_path, ["pkg"])) == [["pkg.a", "pkg.sub.b", "pkg.sub.c"]]
