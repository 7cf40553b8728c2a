"""No import cycles between the modules of cdrr_pin.

The graph is read from the source (the AST), not by importing: an edge A → B for every
``import B`` / ``from B import x`` in A. Two graphs are checked: the module-level one (inside
``if``/``try`` blocks too, but not inside functions or classes, and not under
``if TYPE_CHECKING:``: the imports that run when A is imported), and the whole one, which also
counts the imports deferred into a function and those under ``if TYPE_CHECKING:``. A cycle that
only a deferred import closes still ties two modules into one concept. ``from P import x``
with ``P.x`` a module is an edge to ``P.x``. Importing ``P.x`` also runs ``P/__init__.py``;
that implicit step is not an edge (every submodule would otherwise form a cycle with its
package).
"""

from __future__ import annotations

import ast
from pathlib import Path

import cdrr_pin

PACKAGE = Path(cdrr_pin.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        out[".".join(parts)] = path
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _module_level_imports(body: list[ast.stmt]) -> list[ast.Import | ast.ImportFrom]:
    found: list[ast.Import | ast.ImportFrom] = []
    for node in body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            found.append(node)
        elif isinstance(node, ast.If):
            if not _is_type_checking(node.test):
                found += _module_level_imports(node.body)
            found += _module_level_imports(node.orelse)
        elif isinstance(node, ast.Try):
            for block in (node.body, node.orelse, node.finalbody):
                found += _module_level_imports(block)
            for handler in node.handlers:
                found += _module_level_imports(handler.body)
        elif isinstance(node, ast.With):
            found += _module_level_imports(node.body)
    return found


def _all_imports(tree: ast.Module) -> list[ast.Import | ast.ImportFrom]:
    """Every import statement of a module: module level, in functions, under TYPE_CHECKING."""
    return [node for node in ast.walk(tree) if isinstance(node, ast.Import | ast.ImportFrom)]


def import_graph(deferred: bool = False) -> dict[str, set[str]]:
    """Module → the cdrr_pin modules it imports at module level (``deferred``: anywhere)."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        found = _all_imports(tree) if deferred else _module_level_imports(tree.body)
        for node in found:
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                if node.level:  # relative import
                    base = name.split(".")
                    base = base if is_package else base[:-1]
                    base = base[: len(base) - (node.level - 1)]
                    mod = ".".join([*base, *([node.module] if node.module else [])])
                else:
                    mod = node.module or ""
                targets = [
                    f"{mod}.{alias.name}" if f"{mod}.{alias.name}" in modules else mod
                    for alias in node.names
                ]
            graph[name].update(t for t in targets if t in modules and t != name)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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


def test_the_cycle_finder_finds_a_cycle_and_nothing_else() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_known_edges() -> None:
    graph = import_graph()
    assert "cdrr_pin.errors" in graph["cdrr_pin.allocation.base"]
    assert "cdrr_pin.allocation.result" in graph["cdrr_pin.allocation.base"]
    assert "cdrr_pin.model" in graph["cdrr_pin"]  # from cdrr_pin.model import ...


def test_the_whole_graph_sees_deferred_and_type_checking_imports() -> None:
    module_level, whole = import_graph(), import_graph(deferred=True)
    # cdrr_pin.sim.stability imports Controller only under TYPE_CHECKING
    assert "cdrr_pin.control" not in module_level["cdrr_pin.sim.stability"]
    assert "cdrr_pin.control" in whole["cdrr_pin.sim.stability"]
    # cdrr_pin.scenario.runner imports the executor inside a function
    assert "cdrr_pin.executor" not in module_level["cdrr_pin.scenario.runner"]
    assert "cdrr_pin.executor" in whole["cdrr_pin.scenario.runner"]
    for name, edges in module_level.items():
        assert edges <= whole[name], name


def test_no_import_cycles_in_cdrr_pin() -> None:
    found = cycles(import_graph())
    assert not found, "import cycles (module-level imports): " + "; ".join(
        " <-> ".join(c) for c in found
    )


def test_no_import_cycles_through_deferred_or_type_checking_imports() -> None:
    found = cycles(import_graph(deferred=True))
    assert not found, "import cycles (counting imports in functions and under TYPE_CHECKING): " + (
        "; ".join(" <-> ".join(c) for c in found)
    )
