"""Every Python example in README.md and docs/*.md runs, top to bottom, one namespace per page.

The examples are what users copy first: a renamed function or a changed
signature must fail here, not in their hands. Each page runs in a fresh
folder holding the `domain.poly` its examples read (the square with a hole
of docs/domains.md) and a `docs/` folder for the figures they save.
Examples that need a cluster (`jax.distributed`) are skipped, and so are
those that need gmsh (`import gmsh`) where it is not installed.
"""

import importlib.util
import pathlib
import re

import pytest

import lepp

ROOT = pathlib.Path(__file__).parents[2]
PAGES = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
NEEDS_A_CLUSTER = "jax.distributed"
NEEDS_GMSH = "import gmsh"


def _examples(page: pathlib.Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), re.S)


@pytest.mark.parametrize("page", [p for p in PAGES if _examples(p)], ids=lambda p: p.name)
def test_the_examples_of_a_page_run(page, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs").mkdir()
    lepp.io.write_poly("domain.poly", lepp.PSLG.from_arrays(
        vertices=[[0, 0], [1, 0], [1, 1], [0, 1], [0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]],
        segments=[[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]], holes=[[0.5, 0.5]]))
    namespace = {"__name__": "__docs__"}
    ran = 0
    for i, code in enumerate(_examples(page)):
        if NEEDS_A_CLUSTER in code or (NEEDS_GMSH in code and importlib.util.find_spec("gmsh") is None):
            continue
        exec(compile(code, f"{page.name}, example {i + 1}", "exec"), namespace)
        ran += 1
    assert ran >= 1
