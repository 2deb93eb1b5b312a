"""One table of exit statuses: shadelab.errors.EXIT_STATUSES is the user guide's table, each command
it names is a command, and each row is provoked through the command line (or named below with why not)."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadelab.cli.main import COMMANDS, build_parser
from shadelab.errors import EVERY, EXIT_STATUSES

from helpers import first_line, run_cli

GUIDE = Path(__file__).resolve().parent.parent / "docs" / "user-guide.md"


def guide_rows() -> list[tuple]:
    """The rows of the table under the guide's "## Exit statuses"."""
    section = GUIDE.read_text().split("\n## Exit statuses\n", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ")][1:]   # after the header
    cells = [[c.strip() for c in line.strip().strip("|").split(" | ")] for line in rows]
    assert all(len(c) == 3 for c in cells), cells
    return [(int(s), commands, meaning) for s, commands, meaning in cells]


def test_the_guide_has_the_codes_table():
    assert guide_rows() == [tuple(row) for row in EXIT_STATUSES]


def test_each_command_named_is_a_command_with_that_flag():
    import argparse

    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    assert set(subs) == {"render", "scenes", *COMMANDS}
    for _, commands, _ in EXIT_STATUSES:
        if commands == EVERY:
            continue
        words = commands.split()
        p = subs[words[0]]
        for w in words[1:]:
            if w.startswith("--"):
                assert any(w in a.option_strings for a in p._actions), commands
            else:          # a verb: exercise check
                p = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[w]


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    from shadelab.qa.compare import write_pixels

    d = tmp_path_factory.mktemp("statuses")
    grey = np.full((32, 32, 3), 128, np.uint8)
    write_pixels(d / "grey.png", grey)
    grey[8:16, 8:16] = 255
    write_pixels(d / "block.png", grey)
    return d


def provoke(key: tuple, d: Path) -> subprocess.CompletedProcess:
    """Run the command line that gives row `key` (status, commands)."""
    status, commands = key
    fault = ("import sys\nfrom shadelab.cli import main as cli\n"
             "def fault(args):\n    raise RuntimeError('a fault')\n"
             "cli.cmd_scenes = fault\nsys.exit(cli.main(['scenes']))\n")
    lines = {
        (0, EVERY): lambda: run_cli("scenes"),
        (1, "check"): lambda: run_cli("check", "sphere", "--size", "32x32", "--against", d / "grey.png"),
        (1, "compare"): lambda: run_cli("compare", d / "grey.png", d / "block.png"),
        (1, "exercise check"): lambda: (run_cli("exercise", "start", "lambert", d / "ex"),
                                        run_cli("exercise", "check", "lambert", d / "ex"))[1],
        (1, "doctor"): lambda: no_road(d),
        (3, "doctor"): lambda: run_cli("doctor", env={"MESA_GL_VERSION_OVERRIDE": "3.0"}),
        (2, EVERY): lambda: run_cli("render", "nosuch"),
        (3, "render --strict"): lambda: run_cli("render", "specular", "--size", "32x32", "--strict",
                                                "-o", d / "strict.png"),
        (70, EVERY): lambda: subprocess.run([sys.executable, "-c", fault], capture_output=True, text=True),
        (141, EVERY): lambda: closed_stdout(),
        (130, EVERY): lambda: signalled(signal.SIGINT, d),
        (143, EVERY): lambda: signalled(signal.SIGTERM, d),
    }
    return lines[key]()


def no_road(d: Path) -> subprocess.CompletedProcess:
    """doctor where nothing renders: libEGL and libOSMesa that dlopen refuses (real faults), and the
    numpy backend's rasterizer made unimportable (a fault injected, as the status-70 row injects one)."""
    lib = d / "broken-lib"
    lib.mkdir(exist_ok=True)
    for name in ("libEGL.so.1", "libOSMesa.so.8", "libOSMesa.so.6"):
        (lib / name).write_text("not an ELF file\n")
    code = ("import sys\nsys.modules['shadelab.rasterizer'] = None\nfrom shadelab.cli import main as cli\n"
            "sys.exit(cli.main(['doctor']))\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "LD_LIBRARY_PATH": str(lib)})


def closed_stdout() -> subprocess.CompletedProcess:
    r, w = os.pipe()
    os.close(r)
    try:
        return subprocess.run([sys.executable, "-m", "shadelab", "scenes"], stdout=w, stderr=subprocess.PIPE, text=True)
    finally:
        os.close(w)


def signalled(sig: int, d: Path) -> subprocess.CompletedProcess:
    """A render of a few seconds, signalled once its warning line (printed just before the backend
    starts) is on stderr."""
    p = subprocess.Popen([sys.executable, "-m", "shadelab", "render", "specular", "--backend", "numpy", "--size",
                          "2048x2048", "-o", d / "signalled.png"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    assert first_line(p.stderr).startswith("shadelab: warning: ")
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    return subprocess.CompletedProcess(p.args, p.returncode, out, err)


# rows no test here provokes, and why
NOT_PROVOKED = {
    (1, "bench --sensitivity"): "it renders every reference on two stacks (minutes); its own tests, test_bench.py",
    (1, "playground --measure"): "it needs Chromium and rewrites the references' manifest",
    (1, "docs"): "the site's pages come from the checkout's docs/, which always has pages",
}


@pytest.mark.process
@pytest.mark.parametrize("key", [(s, c) for s, c, _ in EXIT_STATUSES if (s, c) not in NOT_PROVOKED],
                         ids=lambda k: f"{k[0]}-{k[1]}")
def test_each_status_through_the_command_line(key, images):
    r = provoke(key, images)
    assert r.returncode == key[0], (r.returncode, r.stderr)
    if key[0] == 70:
        assert "Traceback" in r.stderr and r.stderr.rstrip().endswith("RuntimeError: a fault")
    else:
        assert "Traceback" not in r.stderr, r.stderr
    if key[0] in (130, 143):
        errors = [line for line in r.stderr.splitlines() if not line.startswith("shadelab: warning: ")]
        assert errors == [f"shadelab: interrupted by {signal.Signals(key[0] - 128).name}"], r.stderr
        assert not (images / "signalled.png").exists()
    if key == (3, "render --strict"):
        assert (images / "strict.png").is_file()


def test_every_row_is_provoked_or_says_why_not():
    keys = [(s, c) for s, c, _ in EXIT_STATUSES]
    assert len(set(keys)) == len(keys) and set(NOT_PROVOKED) <= set(keys)
