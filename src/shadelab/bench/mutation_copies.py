"""The mutation campaign's copies of the tree (shadelab.bench.mutation): the tracked and untracked
(not ignored) files copied into a temporary folder, twice (one kept clean, one for the mutants), a
mutant's edits applied to the copy and undone from the clean one, and the environment a process
in a copy runs with: this tree's .venv, PYTHONPATH=COPY/src so that `shadelab` imports from the
copy (shadelab.bench.mutation_probe checks shadelab.__file__), CI=true.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from shadelab.bench.mutants import Mutant

ROOT = Path(__file__).resolve().parent.parent.parent.parent


class MutantError(Exception):
    """A mutant whose snippet is not where the catalogue says."""


# ------------------------------------------------------------------------------ applying

def locate(root: Path, mutant: Mutant) -> list[dict]:
    """[{path, line}] of each edit's snippet in `root`, or MutantError naming the mutant."""
    out = []
    for path, original, _ in mutant.edits:
        f = root / path
        if not f.exists():
            raise MutantError(f"mutant {mutant.name}: {path} does not exist (re-anchor the catalogue)")
        text = f.read_text()
        count = text.count(original)
        if count != 1:
            raise MutantError(f"mutant {mutant.name}: its snippet {original.strip()[:60]!r} occurs {count} times in "
                              f"{path}, not once (re-anchor the catalogue)")
        out.append({"path": path, "line": text[:text.index(original)].count("\n") + 1 + (original[:1] == "\n")})
    return out

def apply(copy: Path, mutant: Mutant) -> None:
    for path, original, replacement in mutant.edits:
        f = copy / path
        f.write_text(f.read_text().replace(original, replacement, 1))

def restore(copy: Path, clean: Path, mutant: Mutant) -> None:
    for path, _, _ in mutant.edits:
        shutil.copy2(clean / path, copy / path)


# ------------------------------------------------------------------------------ the copies

def clean_copy(root: Path, dest: Path) -> Path:
    """The tree's tracked and untracked (not ignored) files, copied into dest, with the tree's
    .venv linked beside them: a test that runs the installed `.venv/bin/shadelab` (test_atlas's
    card commands) finds it there, and it imports shadelab from the copy's src (PYTHONPATH
    comes before the editable install's path)."""
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=root, check=True,
                            capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        src = root / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    if (root / ".venv").is_dir() and not (dest / ".venv").exists():
        (dest / ".venv").symlink_to(root / ".venv")
    return dest

@contextlib.contextmanager
def two_copies():
    """(tmp, clean, copy): a temporary folder holding two clean copies of the tree, one kept
    clean, one for the mutants; removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="shadelab-mutation-") as tmpdir:
        tmp = Path(tmpdir)
        yield tmp, clean_copy(ROOT, tmp / "clean"), clean_copy(ROOT, tmp / "copy")

# where the copy's references are, when not its own reference_images/ (tests/test_mutation.py: a subset)
REFERENCE_DIR: dict = {}

def copy_env(copy: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("SHADELAB_IMAGE_MODE", "SHADELAB_REFERENCE_DIR",
                                                              "SHADELAB_TEST_OUTPUT", "PYOPENGL_PLATFORM")}
    if REFERENCE_DIR.get("path"):
        env["SHADELAB_REFERENCE_DIR"] = str(REFERENCE_DIR["path"])
    env["SHADELAB_TEST_OUTPUT"] = str(copy / "test-output")
    env["PYTHONPATH"] = str(copy / "src")
    env["CI"] = "true"
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env

def run_python(copy: Path, args: list[str], timeout: int = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=copy, env=copy_env(copy), capture_output=True, text=True,
                          timeout=timeout)
