"""The package's imports form no cycle, and the pipeline's early stages import nothing downstream.

The import graph is read from the source (``ast``, nothing is imported), one node per module of
``biped_hill`` (a package is its ``__init__``). Counted as edges:

- every ``import biped_hill.x`` and ``from biped_hill.x import y`` and their relative forms
  (``from . import x``, ``from ..x import y``), resolved against the importing module's package;
- ``from P import name`` is an edge to the submodule ``P.name`` when that is a module of the
  package (``from . import gait``), else to ``P`` itself (a name defined or re-exported there);
- imports inside functions (and under ``if TYPE_CHECKING:``) as well as at module level: a
  deferred import is deferred, not absent, and a cycle through one is still a cycle (it only
  moves the failure to the call that closes it).

Not counted: the parent package that Python runs before a submodule (``biped_hill.cli`` before
``biped_hill.cli.parser``): it is how packages load, not a dependency the module chooses, and
counting it would make every package ``__init__`` that re-exports its submodules a cycle; and
``importlib.import_module`` with a computed name (the top package's lazy ``__getattr__``), which
is no static import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = "biped_hill"
ROOT = Path(__file__).resolve().parents[1] / PACKAGE


def module_files(root: Path = ROOT, package: str = PACKAGE) -> dict[str, Path]:
    """Every module of the package by its dotted name (a package by its own name, for its __init__)."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = [package, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        modules[".".join(parts)] = path
    return modules


def _absolute(module: str, is_package: bool, level: int, target: str | None) -> str:
    """The absolute name of ``from <level dots><target> import ...`` inside ``module``."""
    if level == 0:
        return target or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    if level > 1:
        base = base[: -(level - 1)]
    return ".".join([*base, target] if target else base)


def import_edges(modules: dict[str, Path], package: str = PACKAGE) -> dict[str, dict[str, int]]:
    """module -> {imported module of the package: line of the first such import}.

    Raises AssertionError for an import of the package that names no module of it: the resolver
    then reads something wrong, and a dropped edge could hide a cycle.
    """
    graph: dict[str, dict[str, int]] = {}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        edges: dict[str, int] = {}
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _absolute(name, is_package, node.level, node.module)
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append(sub if sub in modules else base)
            for target in targets:
                if target != package and not target.startswith(package + "."):
                    continue  # outside the package
                while target not in modules and "." in target:  # `import biped_hill.x.y` names x.y
                    target = target.rsplit(".", 1)[0]
                assert target in modules, f"{path}:{node.lineno} imports {target!r}, which is no module of {package}"
                if target != name:
                    edges.setdefault(target, node.lineno)
        graph[name] = edges
    return graph


def strongly_connected(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of ``graph`` (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    components = []
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(graph[start]))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(graph[child])))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    components.append(sorted(component))
    return components


def a_cycle(graph: dict[str, dict[str, int]], component: list[str]) -> list[str]:
    """One shortest cycle through the first module of a strongly connected component."""
    members = set(component)
    start = component[0]
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:  # breadth first, inside the component, back to the start
        following = []
        for node in frontier:
            for child in graph[node]:
                if child == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [*reversed(path), start]
                if child in members and child not in previous:
                    previous[child] = node
                    following.append(child)
        frontier = following
    raise AssertionError(f"{component} is not strongly connected")


def describe(graph: dict[str, dict[str, int]], cycle: list[str]) -> str:
    """``a (line 3) -> b (line 12) -> a``: each arrow's line is where the module on its left imports."""
    steps = [f"{a} (line {graph[a][b]})" for a, b in zip(cycle, cycle[1:], strict=False)]
    return " -> ".join([*steps, cycle[-1]])


MODULES = module_files()
GRAPH = import_edges(MODULES)

# The pipeline's early stages (README, Layout) and what comes after them. A module of the early
# stages imports nothing of the later ones (services -- errors, files, jsonio, ... -- are used by all).
EARLY_STAGES = {
    "foundations": ("errors", "checks", "params", "paper", "units", "jets", "quadrature"),
    "robot": ("model", "contact"),
    "plan": ("template", "stance", "flight", "plan", "speed", "pitch"),
    "forces": ("dynamics", "actuation", "muscle", "energetics"),
}
DOWNSTREAM = (
    "gait",
    "timeseries",
    "verify",
    "sweep",
    "evaluator",
    "optimize",
    "search",
    "analysis",
    "studies",
    "figures",
    "report",
    "reproduce",
    "drawer",
    "replay",
    "cli",
)


def _in(module: str, names) -> bool:
    return any(module == f"{PACKAGE}.{n}" or module.startswith(f"{PACKAGE}.{n}.") for n in names)


def test_the_graph_is_read_whole():
    # the resolver reads what the package does: the known edges of each kind are there
    assert len(MODULES) > 60
    assert "biped_hill.gait.planned" in GRAPH["biped_hill.gait"]  # `from .planned import ...` in a package
    assert "biped_hill.errors" in GRAPH["biped_hill.cli"]  # `from ..errors import` from a package __init__
    assert "biped_hill.model" in GRAPH["biped_hill.dynamics"]  # a sibling, relative
    assert "biped_hill.cli.parser" in GRAPH["biped_hill.cli"]  # inside a function
    assert "biped_hill.cli.gait" in GRAPH["biped_hill.cli.parser"]  # `from . import gait`: the submodule
    assert "biped_hill" in GRAPH["biped_hill.cli.parser"]  # `from .. import __version__`
    assert "biped_hill.figures" in GRAPH["biped_hill.reproduce"]  # `from . import figures as F`, in a function
    assert "biped_hill.report" in GRAPH["biped_hill.reproduce"]  # the study uses the report, not the reverse


def test_no_module_imports_one_that_imports_it_back():
    cycles = [c for c in strongly_connected(GRAPH) if len(c) > 1]
    described = [describe(GRAPH, a_cycle(GRAPH, c)) for c in cycles]
    assert not cycles, "import cycles:\n" + "\n".join(described)


@pytest.mark.parametrize("stage", list(EARLY_STAGES))
def test_early_stages_import_nothing_downstream(stage):
    upward = [
        f"{module} imports {target} (line {line})"
        for module, edges in GRAPH.items()
        if _in(module, EARLY_STAGES[stage])
        for target, line in edges.items()
        if _in(target, DOWNSTREAM)
    ]
    assert not upward, f"the {stage} stage imports downstream: " + "; ".join(upward)


def test_the_early_stages_keep_their_order():
    # foundations <- robot <- plan <- forces: no stage imports a later one
    order = list(EARLY_STAGES)
    upward = [
        f"{module} ({stage}) imports {target} ({later})"
        for i, stage in enumerate(order)
        for module, edges in GRAPH.items()
        if _in(module, EARLY_STAGES[stage])
        for later in order[i + 1 :]
        for target in edges
        if _in(target, EARLY_STAGES[later])
    ]
    assert not upward, "; ".join(upward)


def test_the_cycle_finder_names_a_cycle():
    # the checker itself, on a small graph with a cycle through a function-level import
    graph = {"a": {"b": 3}, "b": {"c": 7}, "c": {"a": 12}, "d": {"a": 1}}
    cycles = [c for c in strongly_connected(graph) if len(c) > 1]
    assert cycles == [["a", "b", "c"]]
    assert describe(graph, a_cycle(graph, cycles[0])) == "a (line 3) -> b (line 7) -> c (line 12) -> a"
