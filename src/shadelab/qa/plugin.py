"""shadelab's image comparison as a pytest plugin for other projects (`shadelab.qa.plugin`).

Registered by the package's entry point (pyproject.toml, [project.entry-points.pytest11]) and off
unless used: a test asks for the `shadelab_image` fixture and calls its `check`.

    def test_gradient(shadelab_image):
        shadelab_image.check(np.linspace(0, 1, 64)[None, :, None].repeat(64, 0).repeat(3, 2))

    @pytest.mark.shadelab_image(fail=2 / 255, failpercent=0.5, edges=1)
    def test_plot(shadelab_image, tmp_path):
        draw(tmp_path / "plot.png")
        shadelab_image.check(tmp_path / "plot.png", name="plot")

`check(image, name=None)` compares an (H, W, 3) or (H, W) array (uint8, or float in [0, 1]
rounded as an 8-bit file is) or an image file against REFERENCES/NAME.png, with the thresholds and
the edge rule of `shadelab compare` (shadelab.qa.compare.compare_bufs: the marker's keywords are
its options, default idiff's: any difference fails). NAME defaults to the test's name.
REFERENCES is the ini option `shadelab_references` (default reference_images, from the rootdir).

A missing reference fails, a failing comparison fails with its figures; `--shadelab-update` writes
the missing and failing references instead. Every comparison is a row of the report
(shadelab.qa.report, the image tests' page): `--shadelab-report DIR` (default test-output) gets
report.html and images/ (new, reference, |diff| x16, FLIP), failed rows first. Under pytest-xdist
each worker hands its rows to the controller, which writes the page once. The Markdown summary
(shadelab.qa.summary) goes to `--shadelab-summary FILE` or $GITHUB_STEP_SUMMARY, and under GitHub
Actions each failing comparison is one `::error` line.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np
import pytest

from shadelab.errors import UsageError
from shadelab.names import plain_name
from shadelab.qa import compare as C
from shadelab.qa import report, summary

MARKER = "shadelab_image"
UPDATE = "--shadelab-update"
REPORT = "--shadelab-report"
SUMMARY = "--shadelab-summary"
TITLE = "image comparisons (shadelab.qa.plugin)"
REFERENCES_INI = "shadelab_references"
_ROWS = pytest.StashKey[list]()
_WORKER_ROWS = "shadelab_image_rows"


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("shadelab", "image comparisons (shadelab.qa.plugin)")
    group.addoption(UPDATE, action="store_true", default=False,
                    help="write the references that are missing or fail, instead of failing")
    group.addoption(REPORT, metavar="DIR", default=None,
                    help="where report.html and its images go (default: test-output under the rootdir)")
    group.addoption(SUMMARY, metavar="FILE", default=None,
                    help="write the Markdown summary there (default: append to $GITHUB_STEP_SUMMARY when set)")
    parser.addini(REFERENCES_INI, "folder of the reference PNG files, from the rootdir", default="reference_images")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", f"{MARKER}(**thresholds): the thresholds of shadelab compare "
                                       f"({', '.join(C.FIELDS)}) for this test's shadelab_image.check")
    config.stash[_ROWS] = []


def _report_dir(config: pytest.Config) -> Path:
    given = config.getoption(REPORT)
    return Path(given) if given else Path(config.rootpath) / "test-output"


def thresholds_of(marker: pytest.Mark | None) -> C.Thresholds:
    """The marker's keywords as compare.Thresholds; UsageError on a keyword compare has not."""
    given = dict(marker.kwargs) if marker else {}
    unknown = sorted(set(given) - set(C.FIELDS))
    if unknown or (marker and marker.args):
        raise UsageError(f"@pytest.mark.{MARKER} takes the keywords {', '.join(C.FIELDS)}; "
                         f"not {', '.join(unknown) or 'positional arguments'}")
    return C.Thresholds.from_dict(given)


def as_rgb8(image: object) -> np.ndarray:
    """An (H, W, 3) uint8 array from an array or an image file (what an 8-bit PNG of it holds)."""
    import OpenImageIO as oiio

    if isinstance(image, (str, Path)):
        buf = C.open_image(image)
        px = np.asarray(buf.get_pixels(oiio.UINT8))
    else:
        px = np.asarray(image)
    if px.ndim == 2:
        px = px[..., None]
    if px.ndim != 3 or px.shape[2] not in (1, 3) or 0 in px.shape:
        raise UsageError(f"an image is (H, W, 3) or (H, W), not {px.shape}; alpha is not compared: "
                         "pass image[..., :3]")
    if px.shape[2] == 1:
        px = np.repeat(px, 3, axis=2)
    if px.dtype != np.uint8:
        if not np.issubdtype(px.dtype, np.number) or not np.isfinite(px).all():
            raise UsageError("an image array holds numbers: uint8, or finite floats in [0, 1]")
        px = np.clip(np.rint(px.astype(np.float64) * 255.0), 0, 255).astype(np.uint8)
    return np.ascontiguousarray(px)


def _shown_path(path: Path, config: pytest.Config) -> str:
    """PATH from the rootdir where it is inside it (an annotation's file=)."""
    try:
        return str(path.relative_to(config.rootpath))
    except ValueError:
        return str(path)


def default_name(node: pytest.Item) -> str:
    """The test's name as one plain file name: test_x[param] -> test_x-param."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", node.name).strip("-.") or "image"


class ImageCheck:
    """What the shadelab_image fixture gives a test: check(image, name=None)."""

    def __init__(self, request: pytest.FixtureRequest):
        self.node = request.node
        self.config = request.config
        self.references = Path(self.config.rootpath) / self.config.getini(REFERENCES_INI)
        self.outdir = _report_dir(self.config)
        self.update = self.config.getoption(UPDATE)
        self.names: set = set()

    def check(self, image: object, name: str | None = None) -> None:
        """Compare IMAGE with REFERENCES/NAME.png; pytest.fail with the figures when it does not match."""
        try:
            th = thresholds_of(self.node.get_closest_marker(MARKER))
            name = plain_name(name if name is not None else default_name(self.node), "shadelab_image name")
            new = as_rgb8(image)
        except UsageError as e:
            pytest.fail(f"shadelab_image: {e}", pytrace=False)
        if name in self.names:
            pytest.fail(f"shadelab_image: {name!r} checked twice in one test: give each image its own name",
                        pytrace=False)
        self.names.add(name)
        ref_path = self.references / f"{name}.png"
        command = f"pytest {shlex.quote(self.node.nodeid)}"
        row = {"name": name, "command": command, "made": f"test {self.node.nodeid}",
               "file": _shown_path(ref_path, self.config), "tags": {"test file": self.node.nodeid.split("::")[0]}}
        imgdir = self.outdir / "images"
        rel = {"new": f"images/{name}.new.png"}
        imgdir.mkdir(parents=True, exist_ok=True)
        C.write_pixels(self.outdir / rel["new"], new)
        if not ref_path.is_file():
            row |= {"new": rel["new"], "figures": {"reason": "no reference"}}
            if self.update:
                self.references.mkdir(parents=True, exist_ok=True)
                C.write_pixels(ref_path, new)
                self._keep(row | {"verdict": "pass", "reason": f"reference written: {ref_path}"})
                return
            self._keep(row | {"verdict": "fail", "reason": "no reference"})
            pytest.fail(f"{name}: no reference {ref_path}; run pytest {UPDATE} to write it "
                        f"(report: {self.outdir / report.REPORT_PAGE})", pytrace=False)
        try:
            ref = C.open_image(ref_path)
        except UsageError as e:
            self._keep(row | {"new": rel["new"], "verdict": "fail", "reason": str(e), "figures": {"reason": str(e)}})
            pytest.fail(f"{name}: {e}", pytrace=False)
        import OpenImageIO as oiio
        buf = C.buf_from_array(new)
        c = C.compare_bufs(ref, buf, th, f"reference {name}", "new image")
        rel["reference"] = f"images/{name}.reference.png"
        C.write_pixels(self.outdir / rel["reference"], np.asarray(ref.get_pixels(oiio.UINT8))[..., :3])
        if c.metrics:
            rel |= {"diff": f"images/{name}.diff.png", "flip": f"images/{name}.flip.png"}
            C.write_pixels(self.outdir / rel["diff"], C.diff_pixels(ref, buf))
            C.write_pixels(self.outdir / rel["flip"], C.flip_pixels(ref, buf, c.flip_buf))
        row |= rel | {"figures": c.to_json(), "verdict": c.verdict, "reason": c.reason}
        if c.passed:
            self._keep(row)
            return
        if self.update:
            C.write_pixels(ref_path, new)
            self._keep(row | {"verdict": "pass", "reason": f"reference updated (it failed: {c.reason})"})
            return
        self._keep(row)
        pytest.fail(f"{name}: {c.reason}; {c.summary()}; "
                    f"see {self.outdir / report.REPORT_PAGE}, or run pytest {UPDATE} to accept it", pytrace=False)

    def _keep(self, row: dict) -> None:
        self.config.stash[_ROWS].append(row)


@pytest.fixture
def shadelab_image(request: pytest.FixtureRequest) -> ImageCheck:
    """check(image, name=None): the image against the reference folder (shadelab.qa.plugin)."""
    return ImageCheck(request)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error) -> None:
    """pytest-xdist: a worker's rows come to the controller."""
    node.config.stash[_ROWS].extend(getattr(node, "workeroutput", {}).get(_WORKER_ROWS) or [])


def pytest_sessionfinish(session: pytest.Session) -> None:
    rows = session.config.stash[_ROWS]
    out = getattr(session.config, "workeroutput", None)
    if out is not None:            # a pytest-xdist worker: the controller writes the page
        out[_WORKER_ROWS] = rows
        return
    if rows:
        report.write_report(rows, _report_dir(session.config), title=TITLE, backends_link=False)
        summary.write(rows, session.config.getoption(SUMMARY), TITLE)


def pytest_terminal_summary(terminalreporter, config: pytest.Config) -> None:
    """Under GitHub Actions: one ::error workflow command per failing comparison."""
    if summary.in_actions() and getattr(config, "workeroutput", None) is None:
        for line in summary.annotations(config.stash[_ROWS]):
            terminalreporter.write_line(line)
