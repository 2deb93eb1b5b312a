"""Every command of the user guide's ```sh blocks runs as written in a fresh copy of the repository
and gives what the guide says: the picture where it says, `wrote NAME.png` without -o, --time's
median and no picture. `path/to/my.toml` is a scene written from the guide's scene file reference
alone, `model.obj` a mesh file (the README's test, tests/test_docs.py, gives the fresh copy and
the way a command is run)."""

from __future__ import annotations

import re
import shutil

import pytest
from test_docs import fresh_copy, reads, run_readme_line, writes  # noqa: F401 (fresh_copy: a fixture)
from test_scene_reference import rows

from shadelab.meshes import sample_dir

from helpers import ROOT

pytestmark = pytest.mark.process

GUIDE = ROOT / "docs" / "user-guide.md"


def guide_commands() -> list[str]:
    blocks = re.findall(r"^```sh\n(.*?)^```", GUIDE.read_text(), re.S | re.M)
    return [line.strip() for b in blocks for line in b.splitlines() if line.strip() and not line.startswith("#")]


def prerequisites(command: str) -> list[str]:
    """The earlier guide commands whose files `command` reads (test_docs.prerequisites, for the guide)."""
    earlier = guide_commands()
    needed = [c for c in earlier[:earlier.index(command)] if writes(c) & reads(command)]
    return [p for c in needed for p in prerequisites(c)] + needed


def user_scene() -> str:
    """A scene file from the reference page alone: a few keys of its tables at values it allows."""
    page = rows()
    for key in ("camera.eye", "light0.position", "sphere.color", "toggles.shading", "output.size"):
        assert key in page, key                 # the page documents each key written here
    return ('name = "mine"\n[camera]\neye = [0.0, 1.0, 6.0]\n[light0]\nposition = [3.0, 4.0, 5.0, 1.0]\n'
            '[sphere]\ncolor = [0.2, 0.6, 1.0]\n[toggles]\nshading = "phong"\n')


def placeholders(copy) -> None:
    """The guide's stand-ins for the reader's own files."""
    (copy / "path" / "to").mkdir(parents=True, exist_ok=True)
    (copy / "path" / "to" / "my.toml").write_text(user_scene())
    shutil.copy(sample_dir() / "cube.obj", copy / "model.obj")


def test_the_guide_has_commands_and_knows_their_order():
    commands = guide_commands()
    assert ".venv/bin/shadelab render sphere --time 100" in commands
    assert prerequisites(".venv/bin/shadelab render sphere --time 100") == []


@pytest.mark.parametrize("command", guide_commands())
def test_every_guide_command_runs_as_written_and_gives_what_the_guide_says(fresh_copy, command):  # noqa: F811
    placeholders(fresh_copy)
    for earlier in prerequisites(command):
        assert run_readme_line(fresh_copy, earlier).returncode == 0
    for made in writes(command):
        (fresh_copy / made).unlink(missing_ok=True)
    sphere = fresh_copy / "sphere.png"
    sphere.write_bytes(b"an earlier picture")     # --time must leave it; a plain render replaces it
    before = {p.name for p in fresh_copy.iterdir()}
    r = run_readme_line(fresh_copy, command)
    assert r.returncode == 0 and "Traceback" not in r.stderr, f"{command}: {r.returncode}\n{r.stderr[-2000:]}"
    words = command.split()
    new = {p.name for p in fresh_copy.iterdir()} - before
    for made in writes(command):
        assert (fresh_copy / made).is_file(), made
    if words[1] == "render" and "--time" in words:
        assert r.stdout.splitlines()[-1].startswith("median ") and r.stdout.endswith(" ms/frame\n")
        assert sphere.read_bytes() == b"an earlier picture" and not new
    elif words[1] == "render" and "-o" not in words:
        name = {"path/to/my.toml": "mine", "model.obj": "model"}.get(words[2], words[2])
        assert f"wrote {name}.png" in r.stdout.splitlines() and (fresh_copy / f"{name}.png").is_file()
    elif words[1] == "check":
        assert "within 1/255" in r.stdout
    elif words[1] == "scenes":
        assert all(name in r.stdout for name in ("sphere", "shadow", "specular", "sample:cube"))
    assert all(line.startswith("shadelab: warning: ") for line in r.stderr.splitlines()), r.stderr
