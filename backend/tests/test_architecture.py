"""The layering of docs/architecture.md, enforced on the source.

jetsolve's packages import one way (lowest first in ``LAYERS``); no import cycle exists between
its modules, counting imports inside functions; the web app imports only the public API
(``jetsolve`` itself); every module declares ``__all__``; no module grows past ``MAX_LINES``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

BACKEND = Path(__file__).resolve().parents[1]
JETSOLVE = BACKEND / "jetsolve"
APP = BACKEND / "app"

#: jetsolve's layers, lowest first; a module may import its own layer and the ones before it.
LAYERS = (
    ("errors", "formats"),
    ("kernel",),
    ("field", "dynamics", "timeline"),
    ("solve",),
    ("geometry",),
    ("scene",),
    ("trace",),
    ("fit", "deform"),
    ("export",),
    ("cluster",),
    ("cli", "warmup"),
    ("__init__", "_entry"),
)
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}

#: Modules that may import another package's private (compiled) modules: compiled code shares
#: compiled primitives, and the warm-up compiles every kernel.
PRIVATE_USERS = ("jetsolve.warmup",)
MAX_LINES = 620


def _module_name(path: Path) -> str:
    parts = path.relative_to(BACKEND).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _sources(root: Path) -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(root.rglob("*.py"))}


MODULES = _sources(JETSOLVE)


def _imported(path: Path, name: str) -> set[str]:
    """Every module that ``path`` imports, at any depth of the file (lazy imports included)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            found.add(module)
            # `from pkg import submodule` imports the submodule
            found.update(
                f"{module}.{a.name}" for a in node.names if f"{module}.{a.name}" in MODULES
            )
    return found


GRAPH = {
    name: {m for m in _imported(path, name) if m in MODULES and m != name}
    for name, path in MODULES.items()
}


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_every_layer_is_known():
    unknown = {_layer(m) for m in MODULES} - set(RANK)
    assert not unknown, f"add {sorted(unknown)} to LAYERS (and to docs/architecture.md)"


def test_packages_import_one_way():
    upward = [
        f"{m} ({_layer(m)}) imports {t} ({_layer(t)})"
        for m, targets in GRAPH.items()
        for t in targets
        if RANK[_layer(t)] > RANK[_layer(m)]
    ]
    assert not upward, "\n".join(upward)


def test_no_import_cycles():
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(GRAPH[node]):
            if state.get(nxt) == 1:
                cycles.append(" -> ".join(stack[stack.index(nxt) :] + [nxt]))
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(GRAPH):
        if node not in state:
            visit(node)
    assert not cycles, "\n".join(cycles)


def test_private_modules_stay_in_their_package():
    """A private module is used by its own package, or by another package's private module."""
    leaks = []
    for m, targets in GRAPH.items():
        importer_private = m.rpartition(".")[2].startswith("_") or m in PRIVATE_USERS
        for t in targets:
            owner, _, leaf = t.rpartition(".")
            inside = m == owner or m.startswith(owner + ".")
            if leaf.startswith("_") and not inside and not importer_private:
                leaks.append(f"{m} imports the private {t}")
    assert not leaks, "\n".join(leaks)


def test_app_uses_only_the_public_api():
    reaching_in = []
    for path in sorted(APP.rglob("*.py")):
        for module in _imported(path, _module_name(path)):
            if module and module.startswith("jetsolve."):
                reaching_in.append(f"{path.relative_to(BACKEND)} imports {module}")
    assert not reaching_in, "import these names from `jetsolve`:\n" + "\n".join(reaching_in)


def test_public_api_resolves():
    import jetsolve

    missing = [name for name in jetsolve.__all__ if getattr(jetsolve, name, None) is None]
    assert not missing


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_declares_all(name):
    tree = ast.parse(MODULES[name].read_text())
    if MODULES[name].name == "__init__.py" and not tree.body[1:]:
        return  # a package with only its docstring
    declared = any(
        isinstance(node, ast.Assign)
        and any(getattr(t, "id", None) == "__all__" for t in node.targets)
        for node in tree.body
    ) or any(
        isinstance(node, ast.AnnAssign) and getattr(node.target, "id", None) == "__all__"
        for node in tree.body
    )
    assert declared, f"{name} has no __all__"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_is_short(name):
    lines = len(MODULES[name].read_text().splitlines())
    assert lines <= MAX_LINES, f"{name} has {lines} lines; split it by what its parts are about"
