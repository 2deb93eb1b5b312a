"""The mutation campaign's pytest runs (shadelab.bench.mutation): the suite as CI runs it (CI=true,
pytest -x -q -p no:cacheprovider) in the mutant's copy of the tree, the first failing test's id
read from its report; the order the files run in: a mutant's likely killers first, then quick and
pixel-heavy files, then the rest.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

from shadelab.bench.mutation_copies import MutantError, copy_env, venv_is_the_trees

CI_PYTEST = ["-x", "-q", "-p", "no:cacheprovider"]

# the rest of the suite, after a mutant's likely killers: quick and pixel-heavy files first
SUITE_ORDER = ("tests/test_lighting.py", "tests/test_shaders.py", "tests/test_geometry.py",
               "tests/test_shadow_matrix.py", "tests/test_glmath.py", "tests/test_state.py",
               "tests/test_rasterizer.py", "tests/test_numpy_backend.py", "tests/test_equivalence.py",
               "tests/test_witness_suite.py", "tests/test_shadow_fixes.py", "tests/test_analytic.py",
               "tests/test_scene.py", "tests/test_meshes.py", "tests/test_images.py")

# the campaigns' own tests run mutants themselves and check the catalogue against the tree
SKIP_IN_SUITE = ("tests/test_mutation.py", "tests/test_mutation_readout.py")

PYTEST_TIMEOUT = 2400          # the whole suite in one process, on a loaded machine


def run_pytest(copy: Path, targets: list[str], extra: list[str] | None = None) -> dict:
    """pytest as CI runs it, -x; {"passed": bool, "first_failure": id, "seconds"}."""
    t0 = time.time()
    try:
        r = subprocess.run([sys.executable, "-m", "pytest", *CI_PYTEST, *(extra or []), *targets], cwd=copy,
                           env=copy_env(copy), capture_output=True, text=True, timeout=PYTEST_TIMEOUT)
    except subprocess.TimeoutExpired:
        return {"passed": False, "first_failure": f"timed out after {PYTEST_TIMEOUT} s",
                "seconds": round(time.time() - t0, 1), "timed_out": True}
    if not venv_is_the_trees():
        raise MutantError(f"pytest {' '.join(targets)[:200]} in the copy reinstalled shadelab into the shared .venv "
                          f"(run scripts/setup in the tree to point it back)")
    first = None
    for line in r.stdout.splitlines():
        mm = re.match(r"(FAILED|ERROR) (\S+)", line)
        if mm:
            first = mm.group(2)
            break
    if r.returncode not in (0, 5) and first is None:
        first = f"pytest exit {r.returncode}: " + ((r.stdout + r.stderr).strip().splitlines() or [""])[-1][:200]
    return {"passed": r.returncode in (0, 5), "first_failure": first, "seconds": round(time.time() - t0, 1)}

def suite_files(copy: Path, first: tuple) -> list[str]:
    every = sorted(str(p.relative_to(copy)) for p in (copy / "tests").glob("test_*.py"))
    order = [*first, *SUITE_ORDER, *every]
    seen, out = set(), []
    for f in order:
        if f not in seen and f in every and f not in SKIP_IN_SUITE:
            seen.add(f)
            out.append(f)
    return out
