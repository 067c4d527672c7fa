"""The layer order of the package, enforced: every import runs down, no cycle, no private name.

The order is written once, in :data:`linescan.LAYERS` (lowest first). A module may import from
its own layer or from a lower one; lazy imports (inside a function) and imports under
``TYPE_CHECKING`` count like the others.
"""

from __future__ import annotations

import ast
from pathlib import Path

import linescan

SRC = Path(linescan.__file__).parent


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[str, str | None, int]]:
    """(module, imported name or None, line) of every linescan import in ``path``."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [
                (a.name, None, node.lineno) for a in node.names if a.name.startswith("linescan")
            ]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == "linescan" or target.startswith("linescan."):
                found += [(target, a.name, node.lineno) for a in node.names]
    return found


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(SRC.rglob("*.py"))}


def _resolve(target: str, name: str | None, modules: dict[str, Path]) -> str:
    """The module an import binds: ``from a import b`` is module ``a.b`` when that exists."""
    if name is not None and f"{target}.{name}" in modules:
        return f"{target}.{name}"
    return target


def test_every_module_has_a_layer():
    unplaced = [m for m in _modules() if linescan.layer_of(m) is None]
    assert unplaced == []


def test_imports_run_down_the_layers():
    modules = _modules()
    upward = []
    for module, path in modules.items():
        here = linescan.layer_of(module)
        for target, name, line in _imports(path):
            there = linescan.layer_of(_resolve(target, name, modules))
            if None not in (here, there) and there > here:
                upward.append(f"{path.relative_to(SRC)}:{line} imports {target}")
    assert upward == []


def test_no_private_name_crosses_a_module():
    modules = _modules()
    private = []
    for module, path in modules.items():
        for target, name, line in _imports(path):
            bound = _resolve(target, name, modules)
            hidden = [part for part in bound.split(".")[1:] if part.startswith("_")]
            if (
                name is not None
                and name.startswith("_")
                and not name.startswith("__")
                and bound == target
            ):
                hidden.append(name)
            if hidden and bound != module and not bound.startswith(module + "."):
                if hidden == ["__init__"]:
                    continue
                private.append(f"{path.relative_to(SRC)}:{line} imports {target}:{name}")
    assert private == []


def test_no_import_cycle():
    modules = _modules()
    graph = {
        m: {
            _resolve(t, n, modules)
            for t, n, _ in _imports(p)
            if _resolve(t, n, modules) in modules and _resolve(t, n, modules) != m
        }
        for m, p in modules.items()
    }
    # A package's __init__ re-exports its modules; an edge into a package is an edge to it.
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if nxt.startswith(node + "."):
                continue  # a package importing its own modules
            if state.get(nxt) == 1:
                cycles.append(" -> ".join([*path[path.index(nxt) :], nxt]))
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert cycles == []


def test_layer_order_is_pinned():
    assert linescan.LAYERS[0][0] == "errors"
    assert [names[0] for names in linescan.LAYERS][-1] == "cli"
