"""The layout's rules (DESIGN.md, "Layout and dependency direction" and "Rooms and front doors"), measured on a
source tree: forbidden arrows between packages, import circles (imports inside functions included), imports of
private names or inner modules across subpackage boundaries, doors that hold code or list names they do not
describe, and long modules that do not say why. Used by tests/test_layout.py on the project and on small
trees built to break each rule."""
from __future__ import annotations

import ast
from dataclasses import dataclass, field
from pathlib import Path

PACKAGES = ("dsl", "verify", "kinematics", "vision", "mgc", "grammars")
ALLOWED = {"dsl": {"dsl"}, "kinematics": {"dsl", "kinematics"}, "vision": {"dsl", "vision"},
           "verify": {"dsl", "kinematics", "verify"}, "mgc": set(PACKAGES), "grammars": {"grammars"}}
"""Which packages each package may import (DESIGN.md: `dsl` is the base; only `mgc` knows the shipped data)."""

LONG_MODULE = 600
"""Lines past which a module must say in its docstring why it is one module (``long module: …``)."""


@dataclass
class Findings:
    forbidden: list[str] = field(default_factory=list)
    circles: list[list[str]] = field(default_factory=list)
    private: list[str] = field(default_factory=list)
    deep: list[str] = field(default_factory=list)
    doors: list[str] = field(default_factory=list)
    long: list[str] = field(default_factory=list)

    def all(self) -> list[str]:
        return (self.forbidden + [" -> ".join(c) for c in self.circles] + self.private + self.deep + self.doors
                + self.long)


def modules(root: Path) -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join(parts)] = path
    return found


def unit(name: str, packages: set[str]) -> str:
    """The subpackage a module belongs to: its package at depth 2 or 1 (``dsl.htn``, ``mgc.lsp``, ``vision``)."""
    parts = name.split(".")
    for depth in (2, 1):
        candidate = ".".join(parts[:depth])
        if candidate in packages and (len(parts) > depth or name in packages):
            return candidate
    return parts[0]


def _imports(name: str, path: Path, tree: ast.Module, mods: dict[str, Path]):
    """(line, target module or package, imported name or None) for every import of ours, at any depth."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, None
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                yield (node.lineno, sub, None) if sub in mods else (node.lineno, module, alias.name)


def _door_problems(name: str, tree: ast.Module) -> list[str]:
    problems = []
    exported = None
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and node is tree.body[0]:
            continue
        if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] == ["__all__"]:
            exported = [e.value for e in node.value.elts]
            continue
        problems.append(f"{name}: the door holds code (line {node.lineno}); move it into a module")
    if exported is None:
        if tree.body:
            problems.append(f"{name}: the door has no __all__")
        return problems
    doc = ast.get_docstring(tree) or ""
    for public in exported:
        if f"`{public}`" not in doc:
            problems.append(f"{name}: public name {public} has no line in the door's docstring")
    return problems


def check(root: Path) -> Findings:
    import networkx as nx

    mods = modules(root)
    packages = {m for m, p in mods.items() if p.name == "__init__.py"}
    out = Findings()
    graph = nx.DiGraph()
    for name, path in mods.items():
        text = path.read_text(encoding="utf-8")
        tree = ast.parse(text)
        graph.add_node(name)
        lines = text.count("\n") + 1
        if lines > LONG_MODULE and "long module:" not in (ast.get_docstring(tree) or "").lower():
            out.long.append(f"{path.relative_to(root)}: {lines} lines and no 'long module:' reason in its docstring")
        if path.name == "__init__.py" and name.count(".") >= 1 and name.split(".")[0] != "grammars":
            out.doors.extend(_door_problems(name, tree))
        top = name.split(".")[0]
        for line, target, imported in _imports(name, path, tree, mods):
            if target.split(".")[0] not in PACKAGES:
                continue
            where = f"{path.relative_to(root)}:{line}"
            if target.split(".")[0] not in ALLOWED[top]:
                out.forbidden.append(f"{where} {name} -> {target}")
            if target in mods:
                graph.add_edge(name, target)
            here, there = unit(name, packages), unit(target, packages)
            if here == there or name.startswith(there + "."):
                continue
            if (imported and imported.startswith("_")) or any(
                    p.startswith("_") and p != "__init__" for p in target.split(".")):
                out.private.append(f"{where} {name} imports {target}{'.' + imported if imported else ''}")
            elif target != there and target in mods:
                out.deep.append(f"{where} {name} imports {target} (not the door {there})")
    out.circles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    return out
