"""Re-apply the mutants of issue 14 in scratch copies of the tree and see which property tests kill them.

    .venv/bin/python property_tests/mutants.py [--only NAME ...] [--tests PATH ...] [--x64 on|off]

Each mutant is one textual edit of one file under `src/lepp/`. For every
mutant the script copies `src/`, `tests/`, `property_tests/`, `examples/`,
`conftest.py` and `pyproject.toml` to a fresh folder under the system temp
directory, applies the edit there (the string must occur exactly once),
runs pytest on the property tests with `PYTHONPATH` pointing at the copy's
`src/` (the editable install of the real tree comes later on `sys.path`)
and the Hypothesis database switched off, and lists the tests that failed.
The real tree is never edited. A mutant that no test kills is reported as
`SURVIVED`; the run exits non-zero if one did.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: (name, file under src/lepp, old text, new text): the mutants of issue 14, then a few more.
MUTANTS = [
    ("ties broken by local corner index", "kernels/_labels.py",
     "    lo = xp.minimum(triangles, b)\n    hi = xp.maximum(triangles, b)\n",
     "    lo = hi = xp.zeros_like(triangles) + xp.arange(3, dtype=triangles.dtype)\n"),
    ("pinch candidates at >= 5 runs", "kernels/_reductions.py",
     "    return (runs >= 4) | (((packed & 1) == 1) & (runs >= 3))",
     "    return (runs >= 5) | (((packed & 1) == 1) & (runs >= 3))"),
    ("overflow fallback keeps duplicates", "kernels/_reductions.py",
     "    dups, error = _duplicate_pairs(h, candidate, triangles.reshape(-1), region)\n    return counts - dups, error",
     "    dups, error = _duplicate_pairs(h, candidate, triangles.reshape(-1), region)\n    return counts, error"),
    ("dA from the subtree area, not min(A1, A2)", "polygons/_repair.py",
     "    delta = np.abs(np.minimum(s, a - s) - opt)",
     "    delta = np.abs(s - opt)"),
    ("middle criterion off by one", "polygons/_repair.py",
     "        return m // 2\n",
     "        return (m - 1) // 2\n"),
    ("a cut ending at a second tip leaves it open", "polygons/_repair.py",
     "        ends = np.concatenate([origin[he], origin[next_half_edge(he)]])",
     "        ends = origin[he]"),
    ("boundary pinches with three fans ignored", "polygons/_separate.py",
     "    keep = c >= np.where(boundary, 3, 4)",
     "    keep = c >= 4"),
    ("tipless barrier edges never separated", "polygons/_separate.py",
     "        bar = left = find_barriers(left, twins, parent)\n",
     "        bar = left = find_barriers(left, twins, parent)[:0]\n"),
    ("separate() takes the first allowed cut", "polygons/_separate.py",
     "            if score < best_score:",
     "            if best is None:"),
    # beyond the list
    ("A_opt = A / b instead of A / (b + 1)", "polygons/_repair.py",
     "    opt = a / (tips_in_polygon[:, None] + 1.0)",
     "    opt = a / np.maximum(tips_in_polygon[:, None], 1.0)"),
    ("max-area stops one candidate late", "polygons/_repair.py",
     "    return np.argmax(stops, axis=1)\n",
     "    return np.minimum(np.argmax(stops, axis=1) + 1, np.maximum(m - 1, 0))\n"),
    ("a pinch inside a run needs three separators", "polygons/_tips.py",
     "np.where(packed[vertices] >> 1 == 0, 4, 2)", "np.where(packed[vertices] >> 1 == 0, 4, 3)"),
    ("a pinch where one region surrounds the vertex needs five separators", "polygons/_tips.py",
     "np.where(packed[vertices] >> 1 == 0, 4, 2)", "np.where(packed[vertices] >> 1 == 0, 5, 2)"),
    ("a region's two runs need separators too", "polygons/_tips.py",
     "np.where(twice[vertices], 0, ", "np.where(twice[vertices], 2, "),
    ("regions cross PSLG segments", "triangulation/_triangulation.py",
     "        return np.where(self.constrained, tw.shape[0], tw).astype(np.int32)",
     "        return tw"),
]

DEFAULT_TESTS = ["property_tests/test_scale.py", "property_tests/test_rare_paths.py", "property_tests/test_theory.py"]
COPIED = ["src", "tests", "property_tests", "examples", "conftest.py", "pyproject.toml"]


def scratch_copy(dest: str) -> None:
    for name in COPIED:
        src = os.path.join(ROOT, name)
        if os.path.isdir(src):
            shutil.copytree(src, os.path.join(dest, name),
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", "out"))
        else:
            shutil.copy2(src, dest)


def apply(dest: str, path: str, old: str, new: str) -> None:
    full = os.path.join(dest, "src", "lepp", path)
    text = open(full).read()
    if text.count(old) != 1:
        raise SystemExit(f"mutant text found {text.count(old)} times in src/lepp/{path}: update MUTANTS")
    with open(full, "w") as f:
        f.write(text.replace(old, new))


def run_tests(dest: str, tests: list[str], x64: str) -> tuple[list[str], str]:
    env = dict(os.environ, PYTHONPATH=os.path.join(dest, "src"), LEPP_HYPOTHESIS_PROFILE="mutants")
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--x64={x64}", "-rf", "--tb=short", *tests]
    proc = subprocess.run(cmd, cwd=dest, env=env, capture_output=True, text=True)
    out = proc.stdout + proc.stderr
    failed = sorted(set(re.findall(r"^FAILED (\S+)", out, flags=re.M)))
    return failed, out


def first_errors(out: str) -> dict:
    """The first `E   ...` line of every failure section of pytest's output, by test name."""
    found, name = {}, None
    for line in out.splitlines():
        m = re.match(r"^_{3,} (\S+) _{3,}$", line)
        if m:
            name = m.group(1)
        elif name and line.startswith("E  ") and line[1:].strip() and len(found.get(name, "")) < 120:
            found[name] = (found.get(name, "") + " " + line[1:].strip()).strip()[:300]
    return found


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", help="names (substrings) of the mutants to run")
    ap.add_argument("--tests", nargs="*", default=DEFAULT_TESTS)
    ap.add_argument("--x64", choices=("on", "off"), default="on")
    args = ap.parse_args(argv)
    survived = 0
    for name, path, old, new in MUTANTS:
        if args.only and not any(o in name for o in args.only):
            continue
        with tempfile.TemporaryDirectory(prefix="lepp-mutant-") as dest:
            scratch_copy(dest)
            apply(dest, path, old, new)
            failed, out = run_tests(dest, args.tests, args.x64)
        if failed:
            print(f"KILLED   {name}: " + ", ".join(os.path.basename(f) for f in failed), flush=True)
            for test, line in first_errors(out).items():
                print(f"    {test}: {line}", flush=True)
        else:
            survived += 1
            print(f"SURVIVED {name}", flush=True)
            if "error" in out.lower() and "passed" not in out:
                print(out[-2000:])
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
