"""The import graph of the package and of agents/ is acyclic, function-level imports included:
a module imports only modules below it (the Python side of `tests/layers.rs`)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {"latticeweld": ROOT / "envs" / "latticeweld", "agents": ROOT / "agents"}


def _graph() -> dict[str, set[str]]:
    modules: dict[str, Path] = {}
    for pkg, folder in PACKAGES.items():
        for f in folder.glob("*.py"):
            modules[pkg if f.stem == "__init__" else f"{pkg}.{f.stem}"] = f
    graph: dict[str, set[str]] = {}
    for name, f in modules.items():
        pkg = name.split(".")[0]
        targets: set[str] = set()
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = (
                    f"{pkg}.{node.module}"
                    if node.level and node.module
                    else (pkg if node.level else node.module)
                )
                if base is None:
                    continue
                targets.add(base)
                targets.update(f"{base}.{a.name}" for a in node.names)  # `from pkg import module`
            elif isinstance(node, ast.Import):
                targets.update(a.name for a in node.names)
        # The package's __init__ re-exports its modules: an edge into it is not a layer edge.
        graph[name] = {t for t in targets if t in modules and t != name and t not in PACKAGES}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1 on the path, 2 done
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return path[path.index(n) :] + [n]
            if n not in state and (found := visit(n)):
                return found
        state[m] = 2
        path.pop()
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_the_python_import_graph_is_acyclic():
    graph = _graph()
    assert len(graph) > 20 and graph["agents.evaluate"] >= {"agents.policies", "agents.scenarios"}
    cycle = _cycle(graph)
    assert cycle is None, " -> ".join(cycle or [])


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
