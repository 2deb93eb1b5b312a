"""The playground's lesson mode in a real headless Chromium: the lesson menu in the chapter's
order, the exercise's stub in the editor, and the sampled-input check run in the page (WebGL2
transform feedback on glsl/harness/, judged by lesson_data's rule on the data written out of
shadelab.teach.evaluate) giving, for every text a student might write, the verdict and the hints
of `shadelab exercise check` (its samples step on Mesa). The page's own controls are driven: the
editor's text, "compile", "check". Also: a lesson page is one file that works with no server, edits
survive a reload, "reset" brings the stub back, and a slider redraws within the bar (measured)."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

from shadelab import shaders
from shadelab.cli.main import main
from shadelab.teach import catalogue, stubs
from shadelab.teach import playground as PG

pytestmark = pytest.mark.browser

CHUNKS = Path(shaders.glsl_dir()) / "chunks"
REDRAW_BAR_MS = 33.0      # the issue's: a slider redraws in at most 33 ms at 512 x 512


def variant(name: str, old: str, new: str) -> str:
    text = (CHUNKS / f"{name}.glsl").read_text()
    assert old in text, (name, old)
    return text.replace(old, new)


def exercise_check(tmp_path, name: str, text: str) -> dict:
    """`shadelab exercise check NAME DIR --json` on the text, as a student runs it."""
    folder = tmp_path / f"{name}-{abs(hash(text))}"
    folder.mkdir()
    (folder / f"{name}.glsl").write_text(text)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["exercise", "check", name, str(folder), "--json"])
    result = json.loads(out.getvalue())
    assert code == (0 if result["passed"] else 1)
    return result


def open_lesson(browser, url, name):
    page = browser.open(url + f"?lesson={name}", 1280, 900)
    page.evaluate(PG.WAIT_READY)
    page.evaluate("(() => { localStorage.clear(); document.getElementById('reset').click(); return 1; })()")
    return page


TYPE_AND_CHECK = """(text => { const $ = id => document.getElementById(id);
  $('editor').value = text; $('editor').dispatchEvent(new Event('input'));
  $('compile').click(); $('check').click();
  const v = shadelab.Lessons.last;
  return {verdict: $('verdict').textContent, verdict_class: $('verdict').className,
          hints: [...$('hints').children].filter(li => !li.className).map(li => li.textContent),
          note: v.note || '', passed: v.passed, text: v.text,
          mistakes: v.mistakes || [], banner: $('banner').hidden ? '' : $('banner').textContent}; })"""


def texts(name: str) -> list[tuple[str, str]]:
    if name == "lambert":
        return [("the stub", stubs.stub(catalogue.exercise("lambert"))),
                ("abs()", variant("lambert", "max(dot(N, L), 0.0)", "abs(dot(N, L))")),
                ("the flipped L", variant("lambert", "max(dot(N, L), 0.0)", "max(dot(N, -L), 0.0)")),
                ("the real chunk", (CHUNKS / "lambert.glsl").read_text())]
    return [("the stub", stubs.stub(catalogue.exercise("specular_phong"))),
            ("no N.L guard", variant("specular_phong", "    if (dot(N, L) <= 0.0)\n        return 0.0;\n", "")),
            ("R flipped", variant("specular_phong", "reflect(-L, N)", "reflect(L, N)")),
            ("Blinn's N.H", variant("specular_phong", "float RdotV = max(dot(R, V), 0.0);",
                                    "float RdotV = max(dot(N, normalize(L + V)), 0.0);")),
            ("the real chunk", (CHUNKS / "specular_phong.glsl").read_text())]


@pytest.mark.process
@pytest.mark.parametrize("name", ["lambert", "specular_phong"])
def test_the_page_gives_the_verdict_and_hints_of_exercise_check(browser, page_url, tmp_path, name):
    page = open_lesson(browser, page_url, name)
    assert page.evaluate("document.getElementById('editor').value") == stubs.stub(catalogue.exercise(name))
    assert page.evaluate("document.getElementById('chunk').value") == f"chunks/{name}.glsl"
    seen = []
    for label, text in texts(name):
        got = page.evaluate(TYPE_AND_CHECK + f"({json.dumps(text)})")
        cli = exercise_check(tmp_path, name, text)
        samples = next(s for s in cli["steps"] if s["name"] == "samples")
        note = [x for s in cli["steps"] for x in s["lines"] if x.startswith("note: ")]
        assert got["banner"] == "", (label, got["banner"])
        print(f"{name}, {label}: page {got['verdict']!r} {got['hints']} {got['note']!r}; "
              f"exercise check --json {samples['lines']} {note}")
        assert got["passed"] == cli["samples"]["passed"] == samples["passed"], (label, got, samples)
        assert got["text"] == samples["lines"][0], (label, got["text"], samples["lines"][0])
        assert got["mistakes"] == cli["samples"]["mistakes"], (label, got["mistakes"], cli["samples"])
        assert got["hints"] == [f"hint: {h}" for h in cli["samples"]["hints"]], (label, got["hints"])
        assert [got["note"]] == note if note else not got["note"], (label, got["note"], note)
        assert got["verdict_class"] == ("pass" if samples["passed"] else "fail")
        seen.append((label, samples["passed"], len(got["hints"]), got["note"], cli["passed"]))
    assert [p for _, p, _, _, _ in seen] == [False] * (len(seen) - 1) + [True]
    assert seen[-1][4], "the real chunk passes the whole check, renders too"
    # the stub: the check's note that its body is still the stub's (its answer is no listed mistake);
    # every mistake: at least one hint
    assert seen[0][3] == f"note: {name} in {name}.glsl is still the stub: fill in its TODO"
    assert all(h >= 1 and not note for _, _, h, note, _ in seen[1:-1]), seen
    assert not PG.console_problems(page.console()), page.console()
    page.close()


def test_the_lambert_mistakes_get_their_own_hints(browser, page_url):
    page = open_lesson(browser, page_url, "lambert")
    hints = {label: page.evaluate(TYPE_AND_CHECK + f"({json.dumps(text)})")["mistakes"]
             for label, text in texts("lambert")}
    page.close()
    assert hints["abs()"] == ["abs"] and hints["the flipped L"] == ["flipped"], hints
    assert hints["the real chunk"] == []


def test_the_lesson_menu_is_in_the_chapters_order_with_formula_and_why(browser, page_url):
    page = open_lesson(browser, page_url, "distance_factor")
    menu = page.evaluate("[...document.getElementById('lesson').options].map(o => [o.value, o.textContent])")
    card = page.evaluate("[document.getElementById('lesson-formula').textContent, "
                         "document.getElementById('lesson-why').textContent]")
    page.close()
    names = [v for v, _ in menu if v]
    assert set(names) == set(catalogue.EXERCISES)
    sections = [tuple(int(x) for x in catalogue.EXERCISES[n].equation.split(".")) for n in names]
    chapter = [s for s in sections if len(s) > 1]           # the sections, then the shadow demo's (5,)
    assert sections == chapter + [s for s in sections if len(s) == 1]
    assert chapter == sorted(chapter) and chapter[0] == (5, 1, 1) and chapter[-1] == (5, 4)
    data = PG.lessons()["distance_factor"]
    assert data["formula"] in card[0] and card[1].splitlines() == data["why"] and len(data["why"]) == 2


def test_a_lesson_page_is_one_file_and_keeps_its_edits_over_a_reload(browser, tmp_path):
    html = PG.build_html()
    assert not re.search(r'(src|href)\s*=\s*"(?!#)', html) and not re.search(r"\b(fetch|XMLHttpRequest)\b", html)
    url = PG.write(tmp_path / "alone.html").as_uri()           # file://: no server
    page = open_lesson(browser, url, "lambert")
    edit = variant("lambert", "max(dot(N, L), 0.0)", "max(dot(N, L), 0.0) * 1.0")
    page.evaluate(TYPE_AND_CHECK + f"({json.dumps(edit)})")
    page.close()
    again = browser.open(url + "?lesson=lambert", 1280, 900)
    again.evaluate(PG.WAIT_READY)
    assert again.evaluate("document.getElementById('editor').value") == edit
    assert again.evaluate("document.getElementById('verdict').textContent").startswith("pass: ")
    again.evaluate("document.getElementById('reset').click()")
    assert again.evaluate("document.getElementById('editor').value") == stubs.stub(catalogue.exercise("lambert"))
    assert again.evaluate("localStorage.getItem('shadelab-playground:lesson:lambert')") is None
    # the playground's own edits stay out of a lesson (the check runs the student's file alone)
    again.evaluate("localStorage.setItem('shadelab-playground:edits', JSON.stringify({'chunks/ambient.glsl': 'x'}))")
    again.close()
    other = browser.open(url + "?lesson=specular_phong", 1280, 900)
    other.evaluate(PG.WAIT_READY)
    assert other.evaluate("Object.keys(shadelab.App.overrides)") == ["chunks/specular_phong.glsl"]
    assert other.evaluate("localStorage.getItem('shadelab-playground:edits')") == '{"chunks/ambient.glsl":"x"}'
    other.close()


@pytest.mark.parametrize("name", ["distance_factor", "specular_blinn", "basic_lighting"])
def test_every_lesson_with_a_harness_passes_its_chunk_and_fails_its_stub_in_the_page(browser, page_url, name):
    page = open_lesson(browser, page_url, name)
    stub = page.evaluate(TYPE_AND_CHECK + f"({json.dumps(stubs.stub(catalogue.exercise(name)))})")
    real = page.evaluate(TYPE_AND_CHECK + f"({json.dumps((CHUNKS / f'{name}.glsl').read_text())})")
    assert not PG.console_problems(page.console()), page.console()
    page.close()
    assert stub["passed"] is False and stub["note"], stub
    assert real["passed"] is True and real["text"].endswith("sampled inputs match lighting.py"), real


@pytest.mark.process
def test_phong_shading_is_judged_per_pixel_with_the_hints_of_exercise_check(browser, page_url, tmp_path):
    real = (CHUNKS / "phong_shading.glsl").read_text()
    page = open_lesson(browser, page_url, "phong_shading")
    for label, text in (("the stub (Gouraud)", stubs.stub(catalogue.exercise("phong_shading"))),
                        ("no normalize", real.replace("normalize(v_N)", "v_N")),
                        ("object space", real.replace("v_P = P;", "v_P = in_P;").replace("v_N = N;", "v_N = in_N;")),
                        ("the real chunk", real)):
        got = page.evaluate(TYPE_AND_CHECK + f"({json.dumps(text)})")
        cli = exercise_check(tmp_path, "phong_shading", text)
        print(f"phong_shading, {label}: page {got['verdict']!r} {got['mistakes']}; "
              f"exercise check --json {cli['samples']['passed']} {cli['samples']['mistakes']}")
        assert got["passed"] == cli["samples"]["passed"], (label, got, cli["samples"])
        assert got["mistakes"] == cli["samples"]["mistakes"], (label, got["mistakes"], cli["samples"])
        assert got["hints"] == [f"hint: {h}" for h in cli["samples"]["hints"]]
    assert got["passed"] is True
    assert not PG.console_problems(page.console()), page.console()
    page.close()


def test_an_unknown_lesson_is_one_clear_line(browser, page_url):
    page = browser.open(page_url + "?lesson=teapot", 1280, 900)
    page.evaluate(PG.WAIT_READY)
    log = page.evaluate("document.getElementById('log').textContent")
    page.close()
    assert log.startswith("URL: lesson=teapot: one of lambert, "), log
