"""The import graph of the package flows one way (ARCHITECTURE.md, "One downward flow").

Each module may import only modules of its own layer or of a layer listed before it, and
the graph has no cycle. The package's ``__init__`` (the public facade) is left out; so is
the package version, which ``sweep.runner`` reads at call time, and imports made only for
type annotations (under ``if TYPE_CHECKING:``). The parts (``ttbis_core.parts``) register
themselves in ``ttbis_core.registry``, which the layers below them ask at run time.
"""

from __future__ import annotations

import ast
from pathlib import Path

import ttbis_core

ROOT = Path(ttbis_core.__file__).parent

#: the layers of ARCHITECTURE.md's picture, from the first (imported) to the last (importing)
LAYERS = [
    {"errors", "cache", "layouts", "registry", "drawing", "spectra", "cosine_sum"},
    {"params", "load_trains"},
    {"damping", "moving_loads", "eurocode", "creep"},
    {"assembly"},
    {
        "vehicles",
        "structure",
        "irregularity",
        "kernel",
        "profiles",
        "measured",
        "rail_defects",
        "line",
    },
    {"parts"},
    {"cases"},
    {"model"},
    {"limits", "coupled"},
    {"floor", "comfort", "safety", "deck_acceleration"},
    {"indices"},
    {"simulate"},
    {
        "modes",
        "reference",
        "reference_pitch",
        "reference_axles",
        "reference_track",
        "reference_coupled",
        "reference_continuous",
        "paper",
        "report",
        "plotting",
        "assess_plot",
        "irregularity_plot",
        "discrete_plot",
    },
    {"running_quality_plot", "reference_contact", "stability", "contact_plot"},
    {"sweep"},
    {"studies", "assess", "eurocode_study", "irregularity_study", "discrete_study", "convergence"},
    {"running_quality"},
    {"widgets", "notebook", "figures"},
    {"commands"},
    {"assess_cli", "profile_cli", "indices_cli", "deck_acceleration_cli", "convergence_cli"},
    {"cli", "__main__"},
]


def _module(path: Path) -> str:
    """``sweep`` for every file of the sweep subpackage, else the file's stem."""
    parts = path.relative_to(ROOT).with_suffix("").parts
    return parts[0]


def _runtime_nodes(tree: ast.AST):
    """Every node of ``tree`` except those under ``if TYPE_CHECKING:`` (type-only imports)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            continue
        yield node
        yield from _runtime_nodes(node)


def _imports(path: Path) -> set[str]:
    """The package modules (first component) that ``path`` imports at run time, at any depth."""
    found = set()
    in_package = path.parent != ROOT
    for node in _runtime_nodes(ast.parse(path.read_text())):
        if not isinstance(node, ast.ImportFrom) or not node.level:
            continue
        up = node.level - (1 if in_package else 0)
        if up == 0 and in_package:  # within the subpackage
            continue
        if node.module:
            found.add(node.module.split(".")[0])
        else:
            found |= {alias.name for alias in node.names}
    return found - {"__version__"}


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for path in ROOT.rglob("*.py"):
        if path == ROOT / "__init__.py":
            continue
        name = _module(path)
        graph.setdefault(name, set()).update(_imports(path) - {name})
    return graph


def test_every_module_has_a_layer():
    layered = set().union(*LAYERS)
    assert set(_graph()) <= layered, sorted(set(_graph()) - layered)


def test_no_module_imports_a_module_above_it():
    level = {name: i for i, layer in enumerate(LAYERS) for name in layer}
    upward = [
        f"{name} (layer {level[name]}) imports {dep} (layer {level[dep]})"
        for name, deps in _graph().items()
        for dep in deps
        if dep in level and level[dep] > level[name]
    ]
    assert not upward, upward


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    state: dict[str, int] = {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for dep in graph.get(node, ()):
            assert state.get(dep) != 1, " -> ".join(path + [node, dep])
            if dep not in state:
                visit(dep, path + [node])
        state[node] = 2

    for node in graph:
        if node not in state:
            visit(node, [])
