"""The playground's permalink and download, in a real headless Chromium: the URL carries the
editor's edits (code=, deflate-raw then base64url: link.js) in a lesson and in the free editor, and
a page opened from it shows the link's edits before the ones the browser keeps, which it leaves as
they were; past LINK_MAX characters the link leaves the edits out and says so; a broken or hostile
code= is one line and the page opens with the stored edits; the download is the file `shadelab
exercise check NAME DIR` takes as it is (PASS for the stub's right answer, FAIL with the hint for a
mistake)."""

from __future__ import annotations

import base64
import contextlib
import io
import json
import re
import secrets
import time
import zlib
from urllib.parse import parse_qs, urlsplit

import pytest

from shadelab import shaders
from shadelab.cli.main import main
from shadelab.teach import playground as PG
from shadelab.teach.catalogue import EXERCISES
from shadelab.teach.stubs import stub

pytestmark = pytest.mark.browser

LINK_MAX = int(re.search(r"const LINK_MAX = (\d+);", (PG.ASSETS / "link.js").read_text()).group(1))
RIGHT = "return max(dot(N, L), 0.0);"             # the line the lambert stub's TODO asks for
STUB = stub(EXERCISES["lambert"])

SETTLE = "new Promise(r => setTimeout(r, 400))"     # the typing delay, the compression, the URL's update
TYPE = """(async text => { const $ = id => document.getElementById(id);
  $('editor').value = text; $('editor').dispatchEvent(new Event('input')); $('compile').click();
  await """ + SETTLE + """; return {href: location.href, note: $('link-note').textContent}; })"""
EDITOR = "document.getElementById('editor').value"


def open_ready(browser, url, w=1280, h=1000):
    page = browser.open(url, w, h)
    page.evaluate(PG.WAIT_READY)
    return page


def code_of(href: str) -> str | None:
    return parse_qs(urlsplit(href).query).get("code", [None])[0]


def encode(data: bytes) -> str:
    """deflate-raw, then base64url without padding: what link.js writes."""
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    return base64.urlsafe_b64encode(c.compress(data) + c.flush()).decode().rstrip("=")


def test_a_lessons_link_opens_its_edit_before_the_stored_one_and_leaves_that_alone(browser, page_url):
    page = open_ready(browser, page_url + "?lesson=lambert")
    page.evaluate("(() => { localStorage.clear(); document.getElementById('reset').click(); return 1; })()")
    mine = STUB.replace("return 0.0;", RIGHT)
    got = page.evaluate(TYPE + f"({json.dumps(mine)})")
    code = code_of(got["href"])
    assert code and "carries your edits" in got["note"], got
    assert json.loads(zlib.decompress(base64.urlsafe_b64decode(code + "=" * (-len(code) % 4)), -15)) == \
        {"lesson": "lambert", "edits": {"chunks/lambert.glsl": mine}}
    theirs = STUB.replace("return 0.0;", "return dot(N, L);")     # what this browser keeps, say
    page.evaluate(f"localStorage.setItem('shadelab-playground:lesson:lambert', {json.dumps(theirs)})")
    page.close()

    linked = open_ready(browser, got["href"])
    assert linked.evaluate(EDITOR) == mine
    assert linked.evaluate("document.getElementById('link-note').textContent").startswith("opened from a link")
    assert linked.evaluate("document.getElementById('log').textContent").startswith("compiled")
    again = linked.evaluate(TYPE + f"({json.dumps(mine.replace(RIGHT, 'return max(0.0, dot(L, N));'))})")
    assert "max(0.0, dot(L, N))" in json.dumps(zlib.decompress(base64.urlsafe_b64decode(
        code_of(again["href"]) + "=" * (-len(code_of(again["href"])) % 4)), -15).decode())
    assert linked.evaluate("localStorage.getItem('shadelab-playground:lesson:lambert')") == theirs
    assert not PG.console_problems(linked.console())
    linked.close()
    plain = open_ready(browser, page_url + "?lesson=lambert")
    assert plain.evaluate(EDITOR) == theirs
    plain.close()


def test_the_free_editors_link_carries_every_edited_file_and_its_picture(browser, page_url):
    page = open_ready(browser, page_url + "?scene=specular&size=128x128")
    page.evaluate("localStorage.clear()")
    edits = {"chunks/lambert.glsl": "return 0.5 * max(dot(N, L), 0.0);", "chunks/ambient.glsl": "return 0.0 * Ka * Ia;"}
    texts = {}
    for path, new in edits.items():
        text = (shaders.glsl_dir() / path).read_text()
        old = {"chunks/lambert.glsl": RIGHT, "chunks/ambient.glsl": "return Ka * Ia;"}[path]
        assert old in text
        texts[path] = text.replace(old, new)
        page.evaluate(f"""(() => {{ const c = document.getElementById('chunk'); c.value = {json.dumps(path)};
            c.dispatchEvent(new Event('change')); return 1; }})()""")
        got = page.evaluate(TYPE + f"({json.dumps(texts[path])})")
    before = page.evaluate(PNG)
    page.evaluate("localStorage.clear()")
    page.close()
    linked = open_ready(browser, got["href"])
    assert linked.evaluate("shadelab.App.overrides") == texts
    assert linked.evaluate(PNG) == before
    linked.close()
    shipped = open_ready(browser, page_url + "?scene=specular&size=128x128")
    assert shipped.evaluate("shadelab.App.overrides") == {} and shipped.evaluate(PNG) != before
    shipped.close()


PNG = "document.getElementById('canvas').toDataURL('image/png')"


def test_a_link_past_the_limit_leaves_the_edits_out_and_says_so(browser, page_url):
    page = open_ready(browser, page_url + "?lesson=lambert")
    page.evaluate("(() => { localStorage.clear(); document.getElementById('reset').click(); return 1; })()")
    # base64 noise in a comment does not compress: about 3/4 of a character each once deflated
    fits = STUB.replace("return 0.0;", RIGHT + "  // " + secrets.token_urlsafe(3000))
    got = page.evaluate(TYPE + f"({json.dumps(fits)})")
    assert code_of(got["href"]) and len(code_of(got["href"])) <= LINK_MAX, got["note"]
    over = STUB.replace("return 0.0;", RIGHT + "  // " + secrets.token_urlsafe(9000))
    got = page.evaluate(TYPE + f"({json.dumps(over)})")
    assert code_of(got["href"]) is None
    assert f"past the {LINK_MAX} a link carries" in got["note"] and "download" in got["note"], got["note"]
    assert page.evaluate(EDITOR) == over                  # nothing lost: the editor and the browser keep it
    assert page.evaluate("localStorage.getItem('shadelab-playground:lesson:lambert')") == over
    page.close()


def _json(data) -> bytes:
    return json.dumps(data).encode()


BAD_CODES = [
    ("@@notbase64", "not base64url"),
    (base64.urlsafe_b64encode(b"\xff" * 48).decode(), "not deflate-raw data"),         # block type 3: none
    (encode(b"plain text, not JSON"), "not the JSON of the page's edits"),
    (encode(_json({"lesson": "lambert", "edits": ["a"]})), "not the JSON of the page's edits"),
    (encode(_json({"lesson": "lambert", "edits": {"../../etc/passwd": "x"}})), 'no file "../../etc/passwd" in glsl/'),
    (encode(_json({"lesson": "lambert", "edits": {"chunks/lambert.glsl": 7}})), "chunks/lambert.glsl: not text"),
    (encode(_json({"lesson": "ambient", "edits": {"chunks/ambient.glsl": "x"}})),
     "its edits are for the lesson ambient, not the lesson lambert"),
    (encode(_json({"lesson": "lambert", "edits": {"chunks/lambert.glsl": " " * (3 << 20)}})),   # 3 MiB from 3 KB
     f"over {1 << 20} bytes once inflated"),
]


@pytest.mark.parametrize("code,why", BAD_CODES, ids=[w.split(":")[0][:24] for _, w in BAD_CODES])
def test_a_broken_or_hostile_link_is_one_line_and_the_stored_edit_opens(browser, page_url, code, why):
    mine = STUB.replace("return 0.0;", RIGHT)
    page = open_ready(browser, page_url + "?lesson=lambert")
    page.evaluate(f"localStorage.setItem('shadelab-playground:lesson:lambert', {json.dumps(mine)})")
    page.close()
    page = open_ready(browser, page_url + f"?lesson=lambert&code={code}")
    log = page.evaluate("document.getElementById('log').textContent").splitlines()
    assert log[0].startswith("URL: code=") and log[0].endswith(f": {why}; the page opened with your stored edits"), log
    assert log[1].startswith("compiled")
    assert page.evaluate(EDITOR) == mine
    assert not PG.console_problems(page.console())
    page.close()


def download(browser, page, folder, name):
    browser.call("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(folder)})
    page.evaluate("document.getElementById('download').click()")
    deadline = time.monotonic() + 20
    while not (folder / name).is_file() or list(folder.glob("*.crdownload")):
        assert time.monotonic() < deadline, list(folder.iterdir())
        time.sleep(0.05)
    return (folder / name).read_bytes()


def check(folder) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(["exercise", "check", "lambert", str(folder)])
    return status, out.getvalue()


@pytest.mark.process
def test_the_download_is_the_file_exercise_check_takes_as_it_is(browser, page_url, tmp_path):
    page = open_ready(browser, page_url + "?lesson=lambert")
    page.evaluate("(() => { localStorage.clear(); document.getElementById('reset').click(); return 1; })()")
    assert page.evaluate("document.getElementById('download').textContent") == "download lambert.glsl"
    note = page.evaluate("document.getElementById('download-note').textContent")
    assert "shadelab exercise check lambert DIR" in note, note
    for verdict, line in (("PASS", RIGHT), ("FAIL", "return dot(N, L);")):
        text = STUB.replace("return 0.0;", line)
        page.evaluate(TYPE + f"({json.dumps(text)})")
        folder = tmp_path / verdict
        folder.mkdir()
        assert download(browser, page, folder, "lambert.glsl") == text.encode()
        status, out = check(folder)
        assert out.splitlines()[-1] == verdict and status == (0 if verdict == "PASS" else 1), out
        if verdict == "FAIL":
            assert "hint: no N.L > 0 guard" in out, out
    page.close()
    # the free editor saves the file it shows, under its own name: the chapter's chunk passes as it is
    free = open_ready(browser, page_url + "?scene=sphere&size=128x128")
    free.evaluate("""(() => { localStorage.clear(); const c = document.getElementById('chunk');
        c.value = 'chunks/lambert.glsl'; c.dispatchEvent(new Event('change')); return 1; })()""")
    folder = tmp_path / "free"
    folder.mkdir()
    assert download(browser, free, folder, "lambert.glsl") == (shaders.glsl_dir() / "chunks/lambert.glsl").read_bytes()
    assert check(folder)[0] == 0
    free.close()


def test_another_lesson_opens_without_this_ones_edits(browser, page_url):
    """The lesson menu opens the next lesson with no code= of the last one (and no URL complaint)."""
    page = open_ready(browser, page_url + "?lesson=lambert")
    page.evaluate("(() => { localStorage.clear(); document.getElementById('reset').click(); return 1; })()")
    assert code_of(page.evaluate(TYPE + f"({json.dumps(STUB.replace('return 0.0;', RIGHT))})")["href"])
    page.evaluate("""(() => { const s = document.getElementById('lesson'); s.value = 'distance_factor';
        s.dispatchEvent(new Event('change')); return 1; })()""")
    deadline = time.monotonic() + 20
    while True:
        try:
            if "lesson=distance_factor" in page.evaluate("location.search") and \
                    page.evaluate("document.body.dataset.ready") == "yes":
                break
        except RuntimeError:            # the page is being replaced
            pass
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert code_of(page.evaluate("location.href")) is None
    assert page.evaluate("document.getElementById('log').textContent").startswith("compiled")
    assert page.evaluate(EDITOR) == stub(EXERCISES["distance_factor"])
    page.close()
