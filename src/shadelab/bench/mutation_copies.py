"""The mutation campaign's copies of the tree (shadelab.bench.mutation): the tracked and untracked
(not ignored) files copied into a temporary folder, twice (one kept clean, one for the mutants), a
mutant's edits applied to the copy and undone from the clean one, and the environment a process
in a copy runs with: this tree's .venv, PYTHONPATH=COPY/src so that `shadelab` imports from the
copy (shadelab.bench.mutation_probe checks shadelab.__file__), CI=true.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
from importlib import metadata
from pathlib import Path

from shadelab.bench.mutants import Mutant, MutantError

ROOT = Path(__file__).resolve().parent.parent.parent.parent

__all__ = ["ROOT", "Mutant", "MutantError", "apply", "clean_copy", "copy_env", "locate", "restore", "run_python",
           "two_copies", "venv_is_the_trees"]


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

# the copy's one commit: a fixed identity and date, and none of the user's git configuration
GIT_ENV = {"GIT_AUTHOR_NAME": "shadelab mutation", "GIT_AUTHOR_EMAIL": "mutation@shadelab.invalid",
           "GIT_COMMITTER_NAME": "shadelab mutation", "GIT_COMMITTER_EMAIL": "mutation@shadelab.invalid",
           "GIT_AUTHOR_DATE": "2000-01-01T00:00:00Z", "GIT_COMMITTER_DATE": "2000-01-01T00:00:00Z",
           "GIT_CONFIG_GLOBAL": os.devnull, "GIT_CONFIG_NOSYSTEM": "1"}


def clean_copy(root: Path, dest: Path, committed: bool = False) -> Path:
    """The tree's tracked and untracked (not ignored) files, or with `committed` its last commit's
    (what others are editing left out), copied into dest and committed there as a git checkout
    of its own (the tests that list the tree with `git ls-files` or clone it run in the copy as
    in the tree), with the tree's .venv linked beside them: a test that runs the installed
    `.venv/bin/shadelab` (test_atlas's card commands) finds it there, and it imports shadelab
    from the copy's src (PYTHONPATH comes before the editable install's path)."""
    if committed:
        tar = subprocess.run(["git", "archive", "--format=tar", "HEAD"], cwd=root, check=True,
                             capture_output=True).stdout
        dest.mkdir(parents=True, exist_ok=True)
        with tarfile.open(fileobj=io.BytesIO(tar)) as t:
            t.extractall(dest, filter="data")
        # dated before the .venv's install stamp, as the tree's files are after scripts/setup: a
        # test that runs scripts/setup in the copy must not reinstall shadelab into the shared .venv
        stamp = root / ".venv" / ".shadelab-installed"
        when = stamp.stat().st_mtime - 1 if stamp.exists() else 0
        for f in dest.rglob("*"):
            os.utime(f, (when, when), follow_symlinks=False)
    else:
        listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=root, check=True,
                                capture_output=True).stdout.decode().split("\0")
        for rel in filter(None, listed):
            src = root / rel
            if src.is_file():
                (dest / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dest / rel)
    env = {**os.environ, **GIT_ENV}
    for args in (["init", "-q"], ["add", "-A"], ["commit", "-q", "--no-verify", "--no-gpg-sign", "-m", "copy"]):
        subprocess.run(["git", *args], cwd=dest, env=env, check=True, capture_output=True)
    (dest / ".git" / "info").mkdir(exist_ok=True)
    with open(dest / ".git" / "info" / "exclude", "a") as f:      # the link: .gitignore's ".venv/" is a folder's
        f.write("/.venv\n")
    if (root / ".venv").is_dir() and not (dest / ".venv").exists():
        (dest / ".venv").symlink_to(root / ".venv")
    return dest

@contextlib.contextmanager
def two_copies(committed: bool = False):
    """(tmp, clean, copy): a temporary folder holding two clean copies of the tree (or of its
    last commit), one kept clean, one for the mutants; removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="shadelab-mutation-") as tmpdir:
        tmp = Path(tmpdir)
        yield tmp, clean_copy(ROOT, tmp / "clean", committed), clean_copy(ROOT, tmp / "copy", committed)

def venv_is_the_trees() -> bool:
    """Does the shared .venv's editable shadelab still point at this tree? (A copy's test that
    reinstalled it would have every other process import shadelab from the copy.)"""
    try:
        url = json.loads(metadata.distribution("shadelab").read_text("direct_url.json") or "{}").get("url")
    except metadata.PackageNotFoundError:
        return True
    return url in (None, ROOT.as_uri())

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
