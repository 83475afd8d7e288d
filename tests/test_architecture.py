"""The package's structure, read from its source with ``ast``: no import
cycle (deferred imports inside functions included), and no layer imports a
layer above it (docs/architecture.md)."""

import ast
from pathlib import Path

import pytest

import sprayer_drake

PACKAGE_DIR = Path(sprayer_drake.__file__).resolve().parent

LAYERS = (
    "core",
    "terrain",
    "machine",
    "suspension",
    "boom",
    "scenario",
    "analysis",
    "results",
    "trajopt",
    "sim",
    "study",
    "calibration",
    "cli",
)
"""The subpackages from the bottom up: each imports only from itself and
the layers before it. The package's own ``__init__`` (the public API) sits
above them all."""


def package_modules(root: Path, package: str) -> dict[str, Path]:
    """Dotted module name -> file, for every ``.py`` under ``root``."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join([package, *parts])] = path
    return modules


def _resolve(name: str, known: set[str]) -> str | None:
    """The longest known module that ``name`` is or lies in."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def imports_of(module: str, path: Path, known: set[str]) -> set[str]:
    """The package modules ``module`` imports anywhere in its file (top
    level, inside functions, inside ``if``/``try``)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = module.split(".")
                if not is_package:
                    anchor = anchor[:-1]
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            # `from pkg import name`: the submodule pkg.name if it is one
            targets = [
                f"{base}.{alias.name}"
                if f"{base}.{alias.name}" in known
                else base
                for alias in node.names
            ]
        else:
            continue
        for target in targets:
            resolved = _resolve(target, known)
            if resolved is not None and resolved != module:
                found.add(resolved)
    return found


def import_graph(root: Path, package: str) -> dict[str, set[str]]:
    modules = package_modules(root, package)
    known = set(modules)
    return {
        name: imports_of(name, path, known) for name, path in modules.items()
    }


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as [a, b, ..., a], or None (depth-first search)."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def layer(module: str) -> int:
    """Index of the module's layer; the package ``__init__`` is the top."""
    parts = module.split(".")
    if len(parts) == 1:
        return len(LAYERS)
    return LAYERS.index(parts[1])


GRAPH = import_graph(PACKAGE_DIR, "sprayer_drake")


def test_every_module_is_in_a_layer():
    loose = [
        m
        for m in GRAPH
        if len(m.split(".")) > 1 and m.split(".")[1] not in LAYERS
    ]
    assert loose == [], f"modules outside the layers {LAYERS}: {loose}"


def test_no_import_cycle():
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_layer_imports_a_higher_one():
    upward = sorted(
        f"{m} -> {t}"
        for m, targets in GRAPH.items()
        for t in targets
        if layer(t) > layer(m)
    )
    assert upward == [], "imports that run upward:\n" + "\n".join(upward)


def test_the_cycle_check_sees_deferred_imports(tmp_path):
    """A cycle closed only by an import inside a function is found."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from pkg.b import B\n")
    (pkg / "b.py").write_text(
        "B = 1\n\n\ndef late():\n    from pkg import a\n    return a\n"
    )
    graph = import_graph(pkg, "pkg")
    assert graph["pkg.b"] == {"pkg.a"}
    assert find_cycle(graph) == ["pkg.a", "pkg.b", "pkg.a"]


@pytest.mark.parametrize(
    "line, expected",
    [
        ("from . import b", {"pkg.sub.b"}),
        ("from .b import x", {"pkg.sub.b"}),
        ("from .. import c", {"pkg.c"}),
        ("import pkg.sub.b as bee", {"pkg.sub.b"}),
        ("from pkg.sub import nothing_here", {"pkg.sub"}),
    ],
)
def test_relative_and_aliased_imports_resolve(tmp_path, line, expected):
    sub = tmp_path / "pkg" / "sub"
    sub.mkdir(parents=True)
    for path in (
        tmp_path / "pkg" / "__init__.py",
        sub / "__init__.py",
        sub / "b.py",
        tmp_path / "pkg" / "c.py",
    ):
        path.write_text("")
    (sub / "a.py").write_text(line + "\n")
    assert import_graph(tmp_path / "pkg", "pkg")["pkg.sub.a"] == expected


def layer_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """Which other layers each layer (and the package itself) imports."""

    def name(module):
        parts = module.split(".")
        return parts[1] if len(parts) > 1 else parts[0]

    out: dict[str, set[str]] = {name(m): set() for m in graph}
    for module, targets in graph.items():
        out[name(module)] |= {name(t) for t in targets} - {name(module)}
    return out


def test_the_documented_layer_graph_is_the_code():
    """docs/architecture.md shows the layer graph from the top down; it is
    the one the code has."""
    doc = (PACKAGE_DIR.parent / "docs" / "architecture.md").read_text()
    block = doc.split("## Import graph")[1].split("```text\n")[1]
    shown = {}
    for line in block.split("```")[0].strip().splitlines():
        left, _, right = line.partition("->")
        shown[left.strip()] = {
            t.strip() for t in right.split(",") if t.strip()
        }
    assert shown == layer_graph(GRAPH)


def test_importing_every_module_leaves_matplotlib_alone():
    """A library never changes global state on import: the user's
    matplotlib backend (a notebook's inline one, here svg) survives
    importing every module of the package."""
    import os
    import subprocess
    import sys

    code = (
        "import importlib, matplotlib\n"
        f"for name in {sorted(GRAPH)!r}:\n"
        "    if not name.endswith('__main__'):\n"
        "        importlib.import_module(name)\n"
        "print(matplotlib.get_backend())\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code],
        env=dict(os.environ, MPLBACKEND="svg"),
        capture_output=True,
        text=True,
        check=True,
    )
    assert result.stdout.strip() == "svg"


def documented_tree() -> dict[str, set[str]]:
    """Folder (relative to the package, '' its root) -> the ``.py`` files
    docs/architecture.md's "Folder tree" lists in it."""
    doc = (PACKAGE_DIR.parent / "docs" / "architecture.md").read_text()
    block = doc.split("## Folder tree")[1].split("```text\n")[1]
    block = block.split("```")[0]
    tree: dict[str, set[str]] = {}
    stack: list[str] = []
    folder = None
    for line in block.splitlines():
        indent = len(line) - len(line.lstrip(" "))
        words = line.split()
        if not words:
            continue
        if words[0].endswith("/"):
            if indent == 0:
                folder = "" if words[0] == "sprayer_drake/" else None
                stack = []
            else:
                depth = indent // 2
                stack = stack[: depth - 1] + [words[0].rstrip("/")]
                folder = "/".join(stack)
            words = words[1:]
        if folder is None:
            continue
        tree.setdefault(folder, set()).update(
            w for w in words if w.endswith(".py")
        )
    return tree


def test_the_documented_folder_tree_is_the_package():
    """Every module is in docs/architecture.md's folder tree and every
    module there exists (``__init__.py`` may go unlisted)."""
    on_disk: dict[str, set[str]] = {}
    for path in PACKAGE_DIR.rglob("*.py"):
        folder = path.parent.relative_to(PACKAGE_DIR).as_posix()
        on_disk.setdefault("" if folder == "." else folder, set()).add(
            path.name
        )
    shown = documented_tree()
    for files in (*on_disk.values(), *shown.values()):
        files.discard("__init__.py")
    on_disk = {k: v for k, v in on_disk.items() if v or k in shown}
    shown = {k: v for k, v in shown.items() if v or k in on_disk}
    assert shown == on_disk
