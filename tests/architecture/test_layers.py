"""The package's architecture, checked from its source text (docs/algorithm.md, "Layout").

Every import in `src/lepp` (module level or inside a function) is read with
`ast`: the subpackages form layers that import only downwards, no private
name crosses a folder, and the speed devices (threads, forks, aligned
buffers) live in `lepp._accel` and the CLI's reader only.
"""

from __future__ import annotations

import ast
import pathlib
import re

import pytest

import lepp

SRC = pathlib.Path(lepp.__file__).parent

#: Floors, lowest first: a module may import from its own folder and from lower floors only.
FLOORS = {
    "_namespace": -1,  # the lazy package namespaces, below all
    "errors": 0, "_accel": 0, "_version": 0,
    "triangulation": 1,
    "kernels": 2,
    "analysis": 3,
    "polygons": 4,
    "batch": 5,
    "studies": 6, "vem": 6,
    "io": 7,
    "cli": 8,
}


def modules():
    """Every module and stub (a lazy package's `__init__.pyi` names what it imports: lepp._namespace)."""
    for path in sorted([*SRC.rglob("*.py"), *SRC.rglob("*.pyi")]):
        rel = path.relative_to(SRC)
        yield rel, ast.parse(path.read_text(), str(path))


def folder(rel: pathlib.PurePath) -> str:
    if len(rel.parts) == 1 and rel.name in ("__init__.py", "__init__.pyi"):
        return ""
    return rel.parts[0].removesuffix(".py")


def imports(rel, tree):
    """`(target folder, imported names, line)` of every `lepp` import in a module (relative or absolute)."""
    here = list(rel.parent.parts)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)] if node.level > 1 else here
                parts = base + (node.module.split(".") if node.module else [])
            elif node.module and (node.module == "lepp" or node.module.startswith("lepp.")):
                parts = node.module.split(".")[1:]
            else:
                continue
            names = [a.name for a in node.names]
            if not parts:  # `from .. import x` at the top: x is a folder
                for n in names:
                    yield n, [], parts, node.lineno
            else:
                yield parts[0], names, parts, node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("lepp."):
                    parts = a.name.split(".")[1:]
                    yield parts[0], [], parts, node.lineno


ALL = list(modules())


def test_every_folder_has_a_floor():
    folders = {folder(rel) for rel, _ in ALL} - {"", "__main__"}
    assert folders <= set(FLOORS), sorted(folders - set(FLOORS))


def test_imports_only_go_down():
    bad = []
    for rel, tree in ALL:
        src = folder(rel)
        if src in ("", "__main__"):  # lepp/__init__.py re-exports, lepp/__main__.py runs the CLI
            continue
        for target, _, _, line in imports(rel, tree):
            target = target.removesuffix(".py")
            if target != src and target in FLOORS and FLOORS[target] >= FLOORS[src]:
                bad.append(f"{rel}:{line} ({src}, floor {FLOORS[src]}) imports {target} (floor {FLOORS[target]})")
    assert not bad, "\n".join(bad)


def test_no_private_name_crosses_a_folder():
    bad = []
    for rel, tree in ALL:
        src = folder(rel)
        for target, names, parts, line in imports(rel, tree):
            if target == src or src == "":
                continue
            private_module = any(p.startswith("_") for p in parts[1:])
            private_names = [n for n in names if n.startswith("_") and n != "__version__"]
            if private_module or private_names:
                bad.append(f"{rel}:{line} imports {'.'.join(parts)} {private_names or ''}")
    assert not bad, "\n".join(bad)


SPEED_DEVICES = re.compile(r"\bthreading\b|\bos\.fork\b|\bmmap\b|\bconcurrent\.futures\b|\bmultiprocessing\b|jax\._src")


def test_speed_devices_live_in_one_place():
    """Threads, forks and shared memory only in `lepp._accel` (and the CLI's forked reader and progress timer)."""
    allowed = {"_accel/__init__.py", "_accel/_threads.py", "cli/_background_read.py", "cli/_main.py"}  # _main: the progress timer
    found = sorted(str(rel) for rel, _ in ALL if str(rel) not in allowed
                   and SPEED_DEVICES.search((SRC / rel).read_text()))
    assert not found, found


def test_no_private_jax_api_and_no_timings_in_source():
    for rel, _ in ALL:
        text = (SRC / rel).read_text()
        assert "jax._src" not in text, rel
        assert not re.search(r"\b\d+(\.\d+)?\s*(ms|µs)\b", text), f"{rel}: timings belong in docs/performance.md"


def test_the_top_level_is_small_and_the_old_names_are_listed():
    assert len(lepp.__all__) <= 25
    changelog = (SRC.parents[1] / "docs" / "changelog.md").read_text()
    for name, home in lepp._HOME.items():
        assert f"`{name}`" in changelog, f"{name} (moved to lepp.{home}) is not in docs/changelog.md"
        assert getattr(lepp, name) is getattr(getattr(lepp, home), name)


@pytest.mark.parametrize("name", sorted(lepp.__all__))
def test_every_top_level_name_resolves(name):
    assert getattr(lepp, name) is not None


LAZY = ["lepp", "lepp.triangulation", "lepp._accel", "lepp.io", "lepp.polygons", "lepp.studies"]  # lepp._namespace


@pytest.mark.parametrize("package", LAZY)
def test_lazy_namespaces_give_their_modules_names(package):
    """Every name a lazy package's `__init__.pyi` imports is that module's object, found through the package;
    its `__all__` is the stub's; an unknown name is an `AttributeError`."""
    import importlib

    pkg = importlib.import_module(package)
    stub = pathlib.Path(pkg.__file__).with_suffix(".pyi")
    listed = set()
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, ast.ImportFrom):
            for a in node.names:
                home = importlib.import_module(f"{package}.{node.module or a.name}")
                assert getattr(pkg, a.name) is (getattr(home, a.name) if node.module else home), a.name
                listed.add(a.name)
    assert set(pkg.__all__) <= listed <= set(dir(pkg))
    assert len(pkg.__all__) == len(set(pkg.__all__))
    assert not hasattr(pkg, "no_such_name")
