"""The wheel works outside the repository: it is built once (pip wheel, hatchling pinned by
constraints.txt), installed into a fresh venv in a temporary folder, and each command of CASES runs
there with cwd a folder that holds no checkout and no PYTHONPATH. Its outputs are checked: PNGs of the
scene's size that are not blank and equal the checkout's render of the same request pixel for pixel,
HTML pages whose every local src/href resolves, the same text as the checkout's for the commands whose
output is deterministic. Slow (a wheel build and a pip install); CI runs it."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helpers import ROOT, WHEEL_TIMEOUT, clean_env, colours, wheel_in_venv

pytestmark = [pytest.mark.process, pytest.mark.slow]

TIMEOUT = WHEEL_TIMEOUT
_clean_env = clean_env


class Installed:
    def __init__(self, prefix: Path, work: Path):
        self.prefix, self.bin, self.work = prefix, prefix / "bin", work
        self.env = _clean_env(self.bin)

    def python(self, code: str) -> str:
        r = subprocess.run([str(self.bin / "python"), "-c", code], cwd=self.work, env=self.env,
                           capture_output=True, text=True, timeout=TIMEOUT)
        assert r.returncode == 0, r.stderr
        return r.stdout.strip()

    def shadelab(self, argv: tuple, cwd: Path) -> subprocess.CompletedProcess:
        return subprocess.run([str(self.bin / "shadelab"), *argv], cwd=cwd, env=self.env,
                              capture_output=True, text=True, timeout=TIMEOUT)


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Installed:
    base = tmp_path_factory.mktemp("wheel")
    prefix = wheel_in_venv(base)
    work = base / "work"
    work.mkdir()
    return Installed(prefix, work)


# ------------------------------------------------------------------ what the outputs must be

def _pixels(path: Path) -> np.ndarray:
    from shadelab.qa.check import read_rgb8
    return read_rgb8(str(path))


def _checkout(steps: list, cwd: Path) -> subprocess.CompletedProcess:
    """The same steps run by the checkout's shadelab (this process's interpreter); the last one's result."""
    for rc, *argv in steps:
        r = subprocess.run([sys.executable, "-m", "shadelab", *argv], cwd=cwd, capture_output=True, text=True,
                           timeout=TIMEOUT)
        assert r.returncode == rc, f"checkout: shadelab {' '.join(argv)}: exit {r.returncode}\n{r.stderr}"
    return r


def _not_blank(px: np.ndarray, at_least: int = 2) -> None:
    """At least AT_LEAST distinct colours (a shaded render has hundreds; an atlas panel may have two)."""
    n = colours(px)
    assert n >= at_least, f"a blank image: {n} colours"


def png_like_checkout(name: str, scene: str):
    """NAME.png has the scene's size, is not blank, and equals the checkout's render of the same argv."""
    def check(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
        from shadelab.scene import load_scene
        px = _pixels(cwd / name)
        s = load_scene(scene)
        assert px.shape == (s.height, s.width, 3)
        _not_blank(px, 64)
        _checkout(steps, tmp)
        assert np.array_equal(px, _pixels(tmp / name)), "the installed render differs from the checkout's"
    return check


def same_stdout_as_checkout(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
    assert _checkout(steps, tmp).stdout == outs[-1].stdout


def _local_links(page: Path) -> list[str]:
    text = page.read_text()
    assert str(ROOT) not in text, f"{page.name} names the checkout"
    links = re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)["']""", text)
    return [u for u in links if not re.match(r"^(?:[a-z][a-z0-9+.-]*:|#|//)", u, re.I)]


def html_page(name: str, min_links: int = 0):
    """NAME exists, is HTML, and every local src/href in it names a file that exists."""
    def check(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
        page = cwd / name
        text = page.read_text()
        assert "<html" in text.lower() and "</html>" in text.lower()
        links = _local_links(page)
        assert len(links) >= min_links, links
        missing = [u for u in links if not (page.parent / u.split("#")[0].split("?")[0]).is_file()]
        assert not missing, f"{name} references missing files: {missing[:5]}"
        for u in links:
            if u.endswith(".png"):        # each decodes; a picture (not a difference image) is not blank
                px = _pixels(page.parent / u)
                if u.endswith(("method.png", "truth.png", ".reference.png")):
                    _not_blank(px)
    return check


def page_like_checkout(name: str, *words: str):
    """html_page, holding WORDS, and byte for byte the page the checkout writes for the same steps."""
    def check(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
        html_page(name)(cwd, steps, outs, tmp)
        text = (cwd / name).read_text()
        assert all(w in text for w in words), [w for w in words if w not in text]
        _checkout(steps, tmp)
        assert (cwd / name).read_bytes() == (tmp / name).read_bytes(), f"{name} differs from the checkout's"
    return check


def compare_fails_with_diff(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
    assert "FAIL" in outs[-1].stderr
    d = _pixels(cwd / "d.png")
    assert d.shape == (512, 512, 3) and d.any()


def exercise_report(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
    html_page("exercises/lambert-report/report.html", min_links=4)(cwd, steps, outs, tmp)
    assert "FAIL" in outs[-1].stdout and "is still the stub: fill in its TODO" in outs[-1].stdout


def exercise_passes(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
    html_page("exercises/lambert-report/report.html", min_links=4)(cwd, steps, outs, tmp)
    lines = outs[-1].stdout.splitlines()
    assert lines[-1] == "PASS" and "renders: ok" in lines, lines


def refused_in_one_line(what: str, output: str):
    """One line naming WHAT and the reference set, no OUTPUT written."""
    def check(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
        err = outs[-1].stderr.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"shadelab: error: {what} needs the reference images"), err
        assert not (cwd / output).exists()
    return check


def doctor_reports(cwd: Path, steps: list, outs: list, tmp: Path) -> None:
    """The installed doctor finds the default render working, with the facts its --json gives."""
    import json
    text, facts = outs[0].stdout, json.loads(outs[1].stdout)
    assert text.splitlines()[0].startswith("shadelab render: works here"), text
    assert "llvmpipe" in text and "numpy backend" in text, text
    assert isinstance(facts, dict) and facts, facts


# (id, steps: [(exit status, *argv), ...] run in order in one empty folder, check(cwd, steps, outs, tmp))
CASES = [
    ("render-sphere", [(0, "render", "sphere", "-o", "sphere.png")], png_like_checkout("sphere.png", "sphere")),
    ("render-shadow", [(0, "render", "shadow", "-o", "shadow.png")], png_like_checkout("shadow.png", "shadow")),
    ("render-specular", [(0, "render", "specular", "-o", "specular.png")],
     png_like_checkout("specular.png", "specular")),
    ("render-sample", [(0, "render", "sample:torus", "-o", "torus.png")],
     png_like_checkout("torus.png", "sample:torus")),
    ("check", [(0, "check", "sphere")], same_stdout_as_checkout),
    ("compare-same", [(0, "render", "sphere", "-o", "a.png"), (0, "compare", "a.png", "a.png")],
     same_stdout_as_checkout),
    ("compare-differ", [(0, "render", "sphere", "-o", "a.png"),
                        (0, "render", "sphere", "--shading", "phong", "-o", "b.png"),
                        (1, "compare", "a.png", "b.png", "--diff", "d.png")], compare_fails_with_diff),
    ("exercise-stub", [(0, "exercise", "start", "lambert"), (1, "exercise", "check", "lambert")], exercise_report),
    ("exercise-solved", [(0, "exercise", "start", "lambert"), ("solve", "lambert"),
                         (0, "exercise", "check", "lambert")], exercise_passes),
    ("shaders-list", [(0, "shaders", "--list")], same_stdout_as_checkout),
    ("shaders-phong", [(0, "shaders", "phong")], same_stdout_as_checkout),
    ("explain", [(0, "explain")], same_stdout_as_checkout),
    ("docs", [(0, "docs", "-o", "docs")],
     page_like_checkout("docs/equations.html", "<math", "glsl/chunks/lambert.glsl", "lighting.py")),
    ("playground", [(0, "playground", "-o", "pg.html")],
     page_like_checkout("pg.html", "<script", "<style", "float lambert(vec3 N, vec3 L)")),
    # a mode from each atlas module (its code and what it reads: real GLU, a sample mesh, the
    # debug program's GLSL, the shadow pass); test_atlas runs them all from the checkout
    ("atlas-quick", [(0, "atlas", "--quick", "sphere-poles", "mesh-creases", "rounding-ties", "unnormalised-normals",
                      "shadow-colour")], html_page("atlas/index.html", min_links=10)),
    # needs the reference set, which the wheel does not ship: one line, exit 2, nothing written
    ("bench-sensitivity", [(2, "bench", "--sensitivity", "--out", "b")],
     refused_in_one_line("bench --sensitivity", "b")),
    ("playground-measure", [(2, "playground", "--measure")],
     refused_in_one_line("playground --measure", "playground.html")),
    ("doctor", [(0, "doctor"), (0, "doctor", "--json")], doctor_reports),
]


@pytest.mark.parametrize("steps,check", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_the_installed_command_works_outside_the_checkout(installed, tmp_path, steps, check):
    cwd, tmp = tmp_path / "installed", tmp_path / "checkout"
    cwd.mkdir()
    tmp.mkdir()
    outs = []
    for rc, *argv in steps:
        if rc == "solve":      # the exercise solved: the shipped chunk copied in as the student's file
            chunk = Path(installed.python("import shadelab.shaders as s; print(s.glsl_dir())")) / "chunks"
            shutil.copy(chunk / f"{argv[0]}.glsl", cwd / "exercises" / f"{argv[0]}.glsl")
            continue
        r = installed.shadelab(tuple(argv), cwd)
        assert r.returncode == rc, f"shadelab {' '.join(argv)}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
        assert "Traceback" not in r.stderr, r.stderr
        outs.append(r)
    check(cwd, [s for s in steps if s[0] != "solve"], outs, tmp)


def test_the_installed_package_imports_from_the_venv_only(installed):
    prefix = installed.prefix.resolve()
    paths = installed.python("import shadelab, shadelab.shaders, sys; print(shadelab.__file__); "
                             "print(shadelab.shaders.glsl_dir()); print(*sys.path, sep='\\n')").splitlines()
    assert Path(paths[0]).resolve().is_relative_to(prefix), paths[0]
    assert Path(paths[1]).resolve().is_relative_to(prefix), paths[1]
    assert not [p for p in paths[2:] if p and Path(p).resolve().is_relative_to(ROOT)], paths[2:]
    assert installed.python("import shadelab.qa.manifest as r; print(r.IN_CHECKOUT, r.has_reference_set())") \
        == "False False"


def test_the_wheel_ships_every_data_file_and_no_tests_or_references(installed):
    """Every non-Python file of src/shadelab and glsl/, and the documentation's sources, are in the
    installed package, byte for byte; tests/ and reference_images/ are not."""
    pkg = Path(installed.python("import shadelab; print(shadelab.__file__)")).parent
    want = {p.relative_to(ROOT / "src" / "shadelab"): p for p in (ROOT / "src" / "shadelab").rglob("*")
            if p.is_file() and p.suffix not in (".py", ".pyc")}
    want |= {Path("glsl") / p.relative_to(ROOT / "glsl"): p for p in (ROOT / "glsl").rglob("*") if p.is_file()}
    docs = [ROOT / "README.md", ROOT / "LICENSE", ROOT / "CHANGELOG.md", *(ROOT / "docs").rglob("*")]
    want |= {Path("docs_sources") / p.relative_to(ROOT): p for p in docs if p.is_file()}   # shadelab docs
    assert len(want) > 40
    missing = [str(k) for k in want if not (pkg / k).is_file()]
    assert not missing, missing
    assert [str(k) for k, p in want.items() if (pkg / k).read_bytes() != p.read_bytes()] == []
    site = pkg.parent
    for name in ("tests", "reference_images", "scripts"):
        assert not (site / name).exists() and not (pkg / name).exists(), name
    assert not list(site.rglob("manifest.json"))
