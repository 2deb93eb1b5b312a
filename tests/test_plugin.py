"""The pytest plugin other projects use (shadelab.qa.plugin), from a throwaway project outside the
checkout: the wheel built and installed with pytest into a fresh venv (as tests/test_wheel.py
does), a folder holding nothing but two tests that draw images with NumPy, no -p option (the
package's pytest11 entry point loads it) and no PYTHONPATH. A first run fails for want of
references, --shadelab-update writes them, the next passes, a changed picture fails with its
figures, a report row, a summary row and an ::error line that show it, and --shadelab-update
accepts it."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from helpers import WHEEL_TIMEOUT as TIMEOUT
from helpers import clean_env as _clean_env
from helpers import read_png, wheel_in_venv

pytestmark = [pytest.mark.process, pytest.mark.slow]

PROJECT = '''
import numpy as np
import pytest

SHIFT = 0


def picture(shift):
    x = np.linspace(0.0, 1.0, 48)
    img = np.stack([np.tile(x, (32, 1)), np.tile(x[::-1], (32, 1)), np.full((32, 48), 0.5)], axis=2)
    img[8:16, 8 + shift:16 + shift] = 1.0
    return img


def test_gradient(shadelab_image):
    shadelab_image.check(picture(SHIFT))


@pytest.mark.shadelab_image(fail=2 / 255, edges=1)
def test_written(shadelab_image, tmp_path):
    import OpenImageIO as oiio
    path = tmp_path / "drawn.png"
    assert oiio.ImageBuf(np.ascontiguousarray(np.rint(picture(0) * 255).astype(np.uint8))).write(str(path))
    shadelab_image.check(path, name="drawn")
'''


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> tuple[Path, Path, dict]:
    """(the venv's python, the project's folder, its environment)."""
    base = tmp_path_factory.mktemp("plugin")
    prefix = wheel_in_venv(base, "pytest", "pytest-xdist")
    work = base / "project"
    work.mkdir()
    (work / "pytest.ini").write_text("[pytest]\n")
    (work / "test_pictures.py").write_text(PROJECT)
    return prefix / "bin" / "python", work, _clean_env(prefix / "bin")


def run_pytest(project, *args: str, **environ: str) -> subprocess.CompletedProcess:
    python, work, env = project
    env = {k: v for k, v in env.items() if not k.startswith("GITHUB_")} | environ
    return subprocess.run([str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", *args], cwd=work, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT)


def rows(page: Path) -> dict:
    """{name: verdict} of the report's rows."""
    return dict(re.findall(r'data-name="([^"]+)" data-verdict="(\w+)"', page.read_text()))


def test_the_plugin_fails_updates_passes_and_reports_from_the_installed_wheel(project):
    python, work, env = project
    page, refs = work / "test-output" / "report.html", work / "reference_images"

    first = run_pytest(project)
    assert first.returncode == 1, first.stdout + first.stderr
    assert "2 failed" in first.stdout and "no reference" in first.stdout and "--shadelab-update" in first.stdout
    assert not refs.exists()
    assert rows(page) == {"test_gradient": "fail", "drawn": "fail"}

    written = run_pytest(project, "--shadelab-update")
    assert written.returncode == 0 and "2 passed" in written.stdout, written.stdout
    assert sorted(p.name for p in refs.iterdir()) == ["drawn.png", "test_gradient.png"]
    ref = read_png(refs / "test_gradient.png")
    assert ref.shape == (32, 48, 3) and len(np.unique(ref.reshape(-1, 3), axis=0)) > 40

    again = run_pytest(project)
    assert again.returncode == 0 and "2 passed" in again.stdout, again.stdout
    assert rows(page) == {"test_gradient": "pass", "drawn": "pass"}

    # the square moved by three pixels: 48 pixels differ, and the run says which and by how much
    source = (work / "test_pictures.py").read_text()
    (work / "test_pictures.py").write_text(source.replace("SHIFT = 0", "SHIFT = 3"))
    changed = run_pytest(project, "--shadelab-summary", "summary.md", GITHUB_ACTIONS="true")
    assert changed.returncode == 1 and "1 failed, 1 passed" in changed.stdout, changed.stdout
    assert "test_gradient: 48 pixels (3.125%) differ by more than 1e-06" in changed.stdout, changed.stdout
    assert "FLIP mean" in changed.stdout and str(page) in changed.stdout
    assert rows(page) == {"test_gradient": "fail", "drawn": "pass"}
    text = page.read_text()
    assert text.index('data-name="test_gradient"') < text.index('data-name="drawn"')      # failed rows first
    diff = read_png(work / "test-output" / "images" / "test_gradient.diff.png")
    assert (diff.max(axis=2) > 0).sum() == 48
    assert np.array_equal(read_png(refs / "test_gradient.png"), ref), "a failing run changed the reference"
    # the summary's table and the one workflow command, as the image run writes them
    text = (work / "summary.md").read_text()
    assert "1 of 2 references passed, 1 failed" in text, text
    assert re.search(r"^\| test_gradient \| 48 \(3\.12%\) \| 212\.0/255 at \(8, 8\) \| .*"
                     r"`pytest test_pictures\.py::test_gradient` \|$", text, re.M), text
    errors = [line for line in changed.stdout.splitlines() if line.startswith("::error")]
    assert errors == [line for line in errors if line.startswith(
        "::error file=reference_images/test_gradient.png,title=image test_gradient differs from its reference::"
        "48 pixels (3.125%25) differ")] and len(errors) == 1, changed.stdout

    accepted = run_pytest(project, "--shadelab-update")
    assert accepted.returncode == 0, accepted.stdout
    assert not np.array_equal(read_png(refs / "test_gradient.png"), ref)
    assert run_pytest(project).returncode == 0
    (work / "test_pictures.py").write_text(source)


def test_under_xdist_the_workers_rows_make_one_report_summary_and_annotation_each(project):
    """With pytest-xdist (-n 2, the two tests on two workers), --shadelab-update writes both
    references, and a changed picture gives one report with both rows, one summary table row and
    one ::error line: each worker's comparisons reach the controller, which writes them once."""
    python, work, env = project
    xdist = work.parent / "xdist"
    xdist.mkdir()
    (xdist / "pytest.ini").write_text("[pytest]\n")
    (xdist / "test_pictures.py").write_text(PROJECT)
    written = run_pytest((python, xdist, env), "-n", "2", "--shadelab-update")
    assert written.returncode == 0 and "2 passed" in written.stdout, written.stdout
    assert sorted(p.name for p in (xdist / "reference_images").iterdir()) == ["drawn.png", "test_gradient.png"]
    (xdist / "test_pictures.py").write_text(PROJECT.replace("SHIFT = 0", "SHIFT = 3"))
    changed = run_pytest((python, xdist, env), "-n", "2", "--shadelab-summary", "summary.md", GITHUB_ACTIONS="true")
    assert changed.returncode == 1 and "1 failed, 1 passed" in changed.stdout, changed.stdout
    assert "[gw" in changed.stdout, changed.stdout          # (it ran on xdist workers)
    assert rows(xdist / "test-output" / "report.html") == {"test_gradient": "fail", "drawn": "pass"}
    text = (xdist / "summary.md").read_text()
    assert "1 of 2 references passed, 1 failed" in text and text.count("| test_gradient |") == 1, text
    errors = [line for line in changed.stdout.splitlines() if line.startswith("::error")]
    assert len(errors) == 1 and "title=image test_gradient differs" in errors[0], changed.stdout


def test_the_plugin_is_off_unless_used(project):
    """A project's test that asks for nothing of it runs as it would without shadelab: no report,
    no reference folder; a wrong marker keyword is one line naming the keywords."""
    python, work, env = project
    other = work.parent / "other"            # beside the project: its tests are not the project's
    other.mkdir()
    (other / "pytest.ini").write_text("[pytest]\n")
    (other / "test_plain.py").write_text("import pytest\n\ndef test_plain():\n    assert 1 + 1 == 2\n\n"
                                         "@pytest.mark.shadelab_image(tolerance=3)\n"
                                         "def test_bad_marker(shadelab_image):\n    shadelab_image.check([[0]])\n")
    r = subprocess.run([str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_plain.py::test_plain"],
                       cwd=other, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 0, r.stdout
    assert not (other / "test-output").exists() and not (other / "reference_images").exists()
    r = subprocess.run([str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_plain.py::test_bad_marker"],
                       cwd=other, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 1
    assert "shadelab_image: @pytest.mark.shadelab_image takes the keywords fail, failpercent" in r.stdout, r.stdout
    assert "not tolerance" in r.stdout and "Traceback" not in r.stdout
