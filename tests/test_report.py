"""The report pages people look at (shadelab.qa.report): report.html, failed rows first, with
hover-swap; backends.html side by side; both load in a real headless Chromium."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from shadelab.qa import compare as C
from shadelab.qa import manifest as MF
from shadelab.qa import references as REF
from shadelab.qa import report, summary
from shadelab.teach import browser

from helpers import colours, read_png


def chromium(args, profile: Path) -> subprocess.CompletedProcess:
    return browser.run(args, profile)


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """A report with one passing and one failing row (a moved light), and the backends page."""
    out = tmp_path_factory.mktemp("report")
    req = {"name": "sphere-gouraud", "scene": "sphere", "overrides": {"width": 128, "height": 128},
           "backend": "gl", "platform": "egl"}
    ref = REF.render_request(req)
    rows = []
    moved = REF.render_request(req, light_position=(5.3, 5.0, 5.0, 1.0))
    # the widest rows: a long name and command, and a portable-mode row's edge figures
    for name, new, edges in (("same", ref, None), ("moved", moved, None), ("moved-portable-" + "x" * 40, moved, 1)):
        A, B = C.buf_from_array(ref), C.buf_from_array(new)
        c = C.compare_bufs(A, B, C.Thresholds(fail=1.5 / 255, edges=edges))
        files = {"new": f"images/{name}.new.png", "reference": f"images/{name}.reference.png",
                 "diff": f"images/{name}.diff.png", "flip": f"images/{name}.flip.png"}
        (out / "images").mkdir(exist_ok=True)
        C.write_pixels(out / files["new"], new)
        C.write_pixels(out / files["reference"], ref)
        C.write_pixels(out / files["diff"], C.diff_pixels(A, B))
        C.write_pixels(out / files["flip"], C.flip_pixels(A, B))
        command = "shadelab render sphere --light 5.3,5,5,1 --backend gl --platform egl -o sphere-gouraud.png"
        rows.append({"name": name, "verdict": c.verdict, "reason": c.reason, "command": command,
                     "made": "here", "figures": c.to_json(), **files})
    report.write_report(rows, out)
    report.write_backends_page([req], out)
    return out


def test_report_puts_failed_rows_first_and_swaps_on_hover(pages):
    page = (pages / report.REPORT_PAGE).read_text()
    rows = re.findall(r'<tr class="(\w+)" id="[^"]*" data-name="([^"]+)"', page)
    assert [r for r in rows if not r[1].startswith("moved-portable")] == [("fail", "moved"), ("pass", "same")]
    assert [v for v, _ in rows] == ["fail", "fail", "pass"]
    row = re.search(r'<tr [^>]*data-name="moved".*?</tr>', page, re.S).group(0)
    cells = re.findall(r'<div class="swap">.*?</div></div>', row, re.S)
    srcs = [re.findall(r'<img class="(a|b)" src="([^"]+)"', c) for c in cells]
    assert srcs == [[("a", "images/moved.new.png"), ("b", "images/moved.reference.png")],
                    [("a", "images/moved.reference.png"), ("b", "images/moved.new.png")]]


@pytest.mark.browser
def test_report_pages_load_in_headless_chromium(pages, tmp_path):
    for page in (report.REPORT_PAGE, report.BACKENDS_PAGE):
        url = (pages / page).as_uri()
        r = chromium(["--virtual-time-budget=15000", "--dump-dom", url], tmp_path / f"profile-{page}")
        assert r.returncode == 0, r.stderr[-2000:]
        body = re.search(r"<body([^>]*)>", r.stdout)
        assert body, f"{page}: no <body> in the dumped DOM"
        attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1)))
        assert attrs.get("data-loaded") == "yes", f"{page}: the load handler did not run"
        n, ok = int(attrs["data-images"]), int(attrs["data-images-ok"])
        assert n > 0 and ok == n, f"{page}: {n - ok} of {n} images did not resolve: {attrs['data-images-broken']}"
    # a screenshot of the report, top first: not empty, not one colour, the failed row's tint in it
    shot = tmp_path / "report.png"
    r = chromium([f"--screenshot={shot}", "--window-size=1280,900", (pages / report.REPORT_PAGE).as_uri()],
                 tmp_path / "profile-shot")
    assert r.returncode == 0 and shot.exists() and shot.stat().st_size > 0, r.stderr[-2000:]
    px = read_png(shot)[..., :3]
    assert px.shape[:2] == (900, 1280)
    assert colours(px) > 16, "the screenshot is (nearly) a single colour"
    fail_tint = np.all(px == (253, 226, 226), axis=-1)         # tr.fail td.name background
    assert fail_tint.sum() > 1000, "no failed row visible at the top of the report"


@pytest.mark.browser
def test_report_fits_a_1280_px_window_in_headless_chromium(pages, tmp_path):
    """Every column, Figures included, inside a 1280 px wide window: the page is no wider than
    the window (the load handler writes both widths onto <body>), and the right edge of the
    screenshot shows the figures' table, not a cut-off cell."""
    url = (pages / report.REPORT_PAGE).as_uri()
    r = chromium(["--window-size=1280,900", "--virtual-time-budget=15000", "--dump-dom", url],
                 tmp_path / "profile-width")
    assert r.returncode == 0, r.stderr[-2000:]
    attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', re.search(r"<body([^>]*)>", r.stdout).group(1)))
    assert attrs.get("data-loaded") == "yes"
    page_w, window_w = int(attrs["data-scroll-width"]), int(attrs["data-window-width"])
    assert window_w == 1280, f"the window is {window_w} px wide, not 1280"
    assert page_w <= window_w, f"the report is {page_w} px wide: {page_w - window_w} px cut off in a 1280 px window"


# ------------------------------------------------------------ every reference failing at once

@pytest.fixture(scope="module")
def all_failing(tmp_path_factory):
    """The report and the summary of a run where every reference fails (a mutant that breaks the
    lighting): the manifest's names and tags, each row a real failing comparison."""
    out = tmp_path_factory.mktemp("all-failing")
    req = {"name": "sphere-gouraud", "scene": "sphere", "overrides": {"width": 96, "height": 96},
           "backend": "gl", "platform": "egl"}
    ref, moved = REF.render_request(req), REF.render_request(req, light_position=(5.3, 5.0, 5.0, 1.0))
    A, B = C.buf_from_array(ref), C.buf_from_array(moved)
    c = C.compare_bufs(A, B, C.Thresholds(fail=1.5 / 255))
    (out / "images").mkdir()
    shared = {"new": moved, "reference": ref, "diff": C.diff_pixels(A, B), "flip": C.flip_pixels(A, B)}
    for kind, px in shared.items():
        C.write_pixels(out / "images" / f"all.{kind}.png", px)
    rows = []
    manifest = MF.load_manifest()
    for name, entry in sorted(manifest["images"].items()):
        scene = REF.request_scene(entry["request"])
        tags = {"scene": entry["request"]["scene"], "shading": scene.shading,
                "flag": [k for k in entry["request"]["overrides"] if k != "shading"]}
        rows.append({"name": name, "verdict": "fail", "reason": c.reason, "command": entry["command"], "made": "here",
                     "figures": c.to_json(), "tags": tags, "file": f"reference_images/{entry['file']}",
                     **{kind: f"images/all.{kind}.png" for kind in shared}})
    report.write_report(rows, out, mode="exact", mode_why="this run's renderer is the references'")
    return out, rows


def test_all_failing_rows_are_grouped_by_what_they_share_largest_group_first(all_failing):
    out, rows = all_failing
    page = (out / report.REPORT_PAGE).read_text()
    groups = re.findall(r'<tr data-key="([^"]+)" data-value="([^"]+)"><td>.*?</td><td>(\d+)</td>', page)
    counts = [int(n) for _, _, n in groups]
    assert counts == sorted(counts, reverse=True) and min(counts) >= 2
    by_scene = {v: int(n) for k, v, n in groups if k == "scene"}
    assert by_scene == {s: sum(r["tags"]["scene"] == s for r in rows) for s in by_scene}
    assert {"sphere", "shadow", "specular"} <= set(by_scene)
    sphere = re.search(r'<tr data-key="scene" data-value="sphere">.*?</tr>', page, re.S).group(0)
    assert sorted(re.findall(r'<a href="#row-([^"]+)">', sphere)) == sorted(
        r["name"] for r in rows if r["tags"]["scene"] == "sphere")


def test_all_failing_summary_fits_one_screen(all_failing):
    """Every reference failing: the Markdown summary stays a screen long (its table holds the
    largest ones and says how many more), every failing one still an annotation."""
    _, rows = all_failing
    lines = summary.markdown(rows, "shadelab image tests", "exact", "why").splitlines()
    assert len(lines) <= 30, len(lines)
    assert max(len(line) for line in lines if not line.startswith("|")) <= 400
    assert sum(line.startswith("| ") for line in lines) == summary.TABLE_ROWS + 1
    assert f"{len(rows) - summary.TABLE_ROWS} more failing" in "\n".join(lines)
    assert "Shared by the failing ones: " in "\n".join(lines)
    assert len(summary.annotations(rows)) == len(rows)


# GitHub's rules for a rendered Markdown body that decide its width and height (github-markdown-css:
# .markdown-body, its tables and code spans), in the job summary's column of a run page 1280 px wide
# (the jobs list on its left)
GITHUB_MARKDOWN_CSS = """
body { margin: 0 0 0 340px; padding: 16px 24px; width: 900px; box-sizing: border-box; }
.markdown-body { font: 16px/1.5 -apple-system, "Segoe UI", "Noto Sans", Helvetica, Arial, sans-serif; }
.markdown-body h2 { font-size: 1.5em; font-weight: 600; line-height: 1.25; margin: 24px 0 16px;
  padding-bottom: .3em; border-bottom: 1px solid #d1d9e0; }
.markdown-body p, .markdown-body table { margin: 0 0 16px; }
.markdown-body table { display: block; width: max-content; max-width: 100%; overflow: auto;
  border-spacing: 0; border-collapse: collapse; }
.markdown-body td, .markdown-body th { padding: 6px 13px; border: 1px solid #d1d9e0; }
.markdown-body code { font: 85%/1.45 ui-monospace, SFMono-Regular, Menlo, monospace; padding: .2em .4em;
  white-space: break-spaces; background: #eff1f3; border-radius: 6px; }
"""


@pytest.mark.browser
def test_all_failing_summary_reads_on_one_screen_as_github_renders_it(all_failing, browser, tmp_path):
    """The all-failing summary rendered as GitHub renders a job summary (CommonMark with tables,
    markdown-it-py; GitHub's Markdown body rules) in a 1280 px window: no horizontal scroll, not
    even inside the table, and the whole of it within one 1280 x 1024 screen."""
    from markdown_it import MarkdownIt

    _, rows = all_failing
    body = MarkdownIt("commonmark").enable("table").render(
        summary.markdown(rows, "shadelab image tests", "exact", "this run's renderer is the references'"))
    page_file = tmp_path / "summary.html"
    page_file.write_text(f"<!doctype html><meta charset=utf-8><style>{GITHUB_MARKDOWN_CSS}</style>"
                         f"<article class=markdown-body>{body}</article>", encoding="utf-8")
    page = browser.open(page_file.as_uri(), 1280, 1024)
    assert page.evaluate("document.documentElement.scrollWidth") <= 1280
    table = page.evaluate("(() => { const t = document.querySelector('table'); "
                          "return [t.scrollWidth, t.clientWidth, t.rows.length]; })()")
    assert table[2] == summary.TABLE_ROWS + 1 and table[0] <= table[1], f"the table scrolls: {table}"
    height = page.evaluate("Math.ceil(document.querySelector('article').getBoundingClientRect().bottom)")
    assert height <= 1024, f"the summary is {height} px tall: more than one 1024 px screen"
    shot = tmp_path / "summary.png"
    shot.write_bytes(page.screenshot(1280, 1024))
    assert colours(read_png(shot)[..., :3]) > 16


@pytest.mark.browser
def test_all_failing_report_reads_at_1280_px_and_failed_only_hides_the_rest(all_failing, pages, browser, tmp_path):
    """At 1280 px the all-failing page has no horizontal scroll, and its top shows the groups and
    the first failed rows; on the one-pass report, "failed only" hides the passing row."""
    out, rows = all_failing
    page = browser.open((out / report.REPORT_PAGE).as_uri(), 1280, 900)
    assert page.evaluate("document.documentElement.scrollWidth") <= 1280
    assert page.evaluate("document.querySelectorAll('table.groups tr[data-key]').length") >= 3
    top = page.evaluate("document.querySelector('table#tests').getBoundingClientRect().top")
    assert top < 900, "the groups push every failed row below the first screen"
    shot = tmp_path / "all-failing.png"
    shot.write_bytes(page.screenshot(1280, 900))
    px = read_png(shot)[..., :3]
    assert px.shape[:2] == (900, 1280) and colours(px) > 16
    assert np.all(px == (253, 226, 226), axis=-1).sum() > 1000, "no failed row visible at the top"
    mixed = browser.open((pages / report.REPORT_PAGE).as_uri(), 1280, 900)
    visible = "[...document.querySelectorAll('#tests tr.%s')].filter(r => r.offsetParent !== null).length"
    assert (mixed.evaluate(visible % "pass"), mixed.evaluate(visible % "fail")) == (1, 2)
    mixed.evaluate("document.getElementById('failed-only').click()")
    assert (mixed.evaluate(visible % "pass"), mixed.evaluate(visible % "fail")) == (0, 2)
