"""The package's structure, checked from its source: layers point one way, no solver imports
another, nothing outside a solver reads its private state, functions stay small."""

import ast
import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "hoistsim"
LAYERS = ["model", "solvers", "analysis", "app"]  # each may import only those before it


def _modules():
    return sorted(p for p in SRC.rglob("*.py"))


def _imports(path: Path):
    """(absolute module imported, lineno, inside a function?) for every import of ``path``."""
    rel = path.relative_to(SRC.parent).with_suffix("")
    package = list(rel.parts[:-1]) if rel.name != "__init__" else list(rel.parts[:-1])
    tree = ast.parse(path.read_text())
    lazy = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef | ast.AsyncFunctionDef)
            for n in ast.walk(f)}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            names = [name] + [f"{name}.{a.name}" for a in node.names]
            for n in names:
                yield n, node.lineno, id(node) in lazy
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno, id(node) in lazy


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "hoistsim" and parts[1] in LAYERS else None


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_dependencies_point_one_way(path):
    """model <- solvers <- analysis <- app: no module imports a layer above its own.  The one
    exception is ``SimulationResult.plot``, which delegates to ``app.plots`` when called."""
    own = _layer("hoistsim." + ".".join(path.relative_to(SRC).with_suffix("").parts))
    if own is None:  # the package face and its helpers (_schema, errors, ...)
        return
    for name, line, lazy in _imports(path):
        other = _layer(name)
        if other is None:
            continue
        if lazy and name.startswith("hoistsim.app.plots") and own == "analysis":
            continue
        assert LAYERS.index(other) <= LAYERS.index(own), (
            f"{path.relative_to(SRC)}:{line} imports {name} (layer {other} above {own})")


def test_no_solver_imports_another():
    solvers = [p.name for p in (SRC / "solvers").iterdir() if p.is_dir() and p.name != "__pycache__"
               and p.name != "integrators"]
    assert set(solvers) >= {"modal", "direct"}
    for s in solvers:
        for path in (SRC / "solvers" / s).rglob("*.py"):
            for name, line, _ in _imports(path):
                for other in solvers:
                    assert other == s or not name.startswith(f"hoistsim.solvers.{other}"), (
                        f"{path.relative_to(SRC)}:{line} imports the {other} solver")


def test_integrators_know_nothing_of_ropes():
    for path in (SRC / "solvers" / "integrators").rglob("*.py"):
        for name, line, _ in _imports(path):
            assert not name.startswith(("hoistsim.model", "hoistsim.solvers.modal",
                                        "hoistsim.solvers.direct", "hoistsim.analysis")), (
                f"{path.relative_to(SRC)}:{line} imports {name}")
        text = path.read_text()
        assert not re.search(r"`(solver|system|motion)\.\w+`", text), path  # no case-file keys


_PRIVATE = re.compile(r"(?<![\w.])(?!self\b|cls\b)([a-z]\w*)\.(_[a-z]\w*)")


@pytest.mark.parametrize("layer", ["analysis", "app"])
def test_nothing_outside_a_solver_reads_its_private_state(layer):
    """An attribute with a leading underscore is read only by its own object (``self._x``):
    grep for ``name._attr`` outside the solvers finds nothing."""
    for path in (SRC / layer).rglob("*.py"):
        for k, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#")[0]
            for m in _PRIVATE.finditer(code):
                assert m.group(1) in ("np", "os", "sys"), (
                    f"{path.relative_to(SRC)}:{k} reads {m.group(0)}")


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_functions_stay_small(path):
    """No function body over 60 lines (docstring excluded).  Modules are carved by concept,
    not by a line cap (that is for review)."""
    text = path.read_text()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            doc = isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            start = body[0].end_lineno + 1 if doc and len(body) > 1 else body[0].lineno
            assert node.end_lineno - start + 1 <= 60, f"{node.name} is too long"


def test_the_cli_starts_without_the_numerics():
    """``hoistsim --help`` imports neither numpy's consumers nor xarray, dask or scipy."""
    import subprocess
    import sys

    code = ("import sys; from hoistsim.app.cli import main; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('scipy', 'xarray', 'dask', 'matplotlib', 'netCDF4', 'numpy')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def _module_graph():
    """module -> the modules of hoistsim it imports (at the top, in a function or for type
    checking alike; a package's own ``__init__`` above a module does not count)."""
    mods = {}
    for p in _modules():
        parts = list(p.relative_to(SRC.parent).with_suffix("").parts)
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p

    def resolve(name):
        parts = name.split(".")
        while parts and ".".join(parts) not in mods:
            parts.pop()
        return ".".join(parts) or None

    graph = {}
    for m, p in mods.items():
        targets = {resolve(name) for name, _, _ in _imports(p)}
        graph[m] = {t for t in targets if t and t != m and not m.startswith(t + ".")}
    return graph


def test_no_import_circle():
    """No module imports, even lazily, one that imports it back (the output transaction
    and the collocation integrator were circles): the imports form a layered graph."""
    graph = _module_graph()
    done, path = set(), []

    def visit(m):
        if m in path:
            raise AssertionError("import circle: " + " -> ".join(path[path.index(m):] + [m]))
        if m in done:
            return
        path.append(m)
        for t in sorted(graph[m]):
            visit(t)
        path.pop()
        done.add(m)

    for m in sorted(graph):
        visit(m)
