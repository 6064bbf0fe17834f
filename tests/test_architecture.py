"""The core's layers: no import cycle, and no layer imports one above it.

Every ``import`` of a fallbench module counts, also those inside functions (a lazy
import hides a cycle from Python, not from the design).
"""

from __future__ import annotations

import ast
from pathlib import Path

import fallbench

ROOT = Path(fallbench.__file__).resolve().parent
#: Lower layers first; a module may import its own layer and the layers before it.
LAYERS = [
    {"fallbench", "fallbench.errors", "fallbench.fileio", "fallbench.yamlio"},
    {"fallbench.core"},
    {"fallbench.physics"},
    {"fallbench.config"},
    {"fallbench.run", "fallbench.metrics"},
    {"fallbench.learn"},
    {"fallbench.envs"},
    {"fallbench.report"},
    {"fallbench.cli", "fallbench.testing"},
]


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(path: Path, name: str) -> set[str]:
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "fallbench"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "fallbench":
                continue
            out.add(mod)
            for alias in node.names:  # `from fallbench.core import plugins`
                out.add(f"{mod}.{alias.name}")
    return out


def graph() -> dict[str, set[str]]:
    modules = {module_name(p): p for p in ROOT.rglob("*.py")}
    return {name: {m for m in imports_of(path, name) if m in modules and m != name}
            for name, path in modules.items()}


def layer_of(module: str) -> int:
    for i, layer in enumerate(LAYERS):
        for prefix in layer:
            if module == prefix or (prefix != "fallbench" and module.startswith(prefix + ".")):
                return i
    raise AssertionError(f"{module} is in no layer of tests/test_architecture.py")


def test_no_import_cycle():
    g = graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(g[node]):
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt):] + [nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(g):
        if node not in state:
            visit(node)


def test_no_layer_imports_a_higher_one():
    bad = [f"{a} (layer {layer_of(a)}) imports {b} (layer {layer_of(b)})"
           for a, deps in sorted(graph().items()) for b in sorted(deps)
           if layer_of(b) > layer_of(a)]
    assert not bad, "\n".join(bad)


def test_core_imports_no_engine():
    engines = ("mujoco", "pybullet", "dartpy")
    bad = []
    for path in ROOT.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            bad += [f"{path.relative_to(ROOT)}: {n}" for n in names
                    if n.split(".")[0] in engines]
    assert not bad, bad
