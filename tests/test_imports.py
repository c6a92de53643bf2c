"""The package's import graph (docs/architecture.md §1): no cycles, and every layer imports only
from the layers to its left, ``constants → profiles → contact → fem → mbs → envs → viz``.

The graph is read from the source (`ast`), so it sees every ``import`` statement — at module level
and inside functions alike: a function-local import that closes a cycle still ties two modules
together (it only defers the failure to the first call), and an upward one still makes a lower
layer depend on a higher one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import rail_env

ROOT = Path(rail_env.__file__).parent
#: the layers from left (lowest) to right; modules of one layer may import each other (acyclically)
LAYERS = ("base", "profiles", "contact", "fem", "mbs", "envs", "viz", "top")
#: top-level modules and packages and their layer; the package's own __init__, the command line,
#: its commands and the training helpers (SB3 runs, their reports and figures) sit above everything:
#: they wire the layers together
LAYER_OF = {"_validation": "base", "_lazy": "base", "_cache": "base", "_numba_cache": "base", "_ray": "base", "_progress": "base", "constants": "base", "units": "base",
            "profiles": "profiles", "contact": "contact", "fem": "fem", "mbs": "mbs", "envs": "envs",
            "viz": "viz", "training": "top", "studies": "top", "cli": "top", "commands": "top", "__init__": "top", "__main__": "top"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in ROOT.rglob("*.py")}


def _resolve(name: str, modules) -> str | None:
    """The rail_env module an imported name refers to (a package's attribute → the package)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph() -> dict[str, set[str]]:
    """{module: the rail_env modules it imports} (package __init__ modules by package name)."""
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        is_pkg = path.name == "__init__.py"
        package = name if is_pkg else name.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - node.level + 1]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                # "from pkg import sub" imports the submodule pkg.sub if there is one
                targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in modules else mod for a in node.names]
            for t in targets:
                if t.split(".")[0] == "rail_env":
                    r = _resolve(t, modules)
                    if r and r != name:
                        deps.add(r)
        graph[name] = deps
    return graph


def layer(module: str) -> str:
    parts = module.split(".")
    return "top" if len(parts) == 1 else LAYER_OF[parts[1]]


def _cycles(graph) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_module_has_a_layer():
    unknown = sorted({m.split(".")[1] for m in _modules() if "." in m} - set(LAYER_OF))
    assert not unknown, f"top-level modules without a layer in LAYER_OF: {unknown}"


def test_no_import_cycles():
    cycles = _cycles(import_graph())
    assert not cycles, "import cycles:\n" + "\n".join(" ↔ ".join(c) for c in cycles)


def test_layers_import_only_to_the_left():
    rank = {name: i for i, name in enumerate(LAYERS)}
    upward = [f"{m} ({layer(m)}) imports {d} ({layer(d)})"
              for m, deps in sorted(import_graph().items()) for d in sorted(deps)
              if rank[layer(d)] > rank[layer(m)]]
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_the_graph_sees_function_local_imports():
    """The walker itself: a lazy import inside a function is an edge (mbs.dynamics imports the
    integrators at module level; the detailed element is imported where it is used)."""
    g = import_graph()
    assert "rail_env.mbs.integrators" in g["rail_env.mbs.dynamics"]
    assert any(d.startswith("rail_env.contact") for d in g["rail_env.mbs.forces.wheel_rail_detailed"])
