"""The lessons of ambient (5.1.2), Gouraud shading (5.3) and the shadow matrix in a real headless
Chromium: each in the lesson menu, its stub in the editor, and for the stub, every classic
mistake as the class benchmark writes it (shadelab.teach.answers), a wrong answer no mistake
explains and the real chunk, the page's verdict, mistake ids and hints equal to those of
`shadelab exercise check --json` (its samples step on Mesa; a stage's per pixel, where the page
compares with the chapter's own program and the command with the NumPy rasterizer)."""

from __future__ import annotations

import json

import pytest
from test_playground_lessons import TYPE_AND_CHECK, exercise_check, open_lesson

from shadelab.teach import answers, catalogue, samples, stubs
from shadelab.teach import playground as PG

pytestmark = [pytest.mark.browser, pytest.mark.process]

NEW = ["ambient", "gouraud_shading", "shadow_matrix"]


def texts(name: str) -> list[tuple[str, list, str]]:
    """(label, the mistake ids the command gives, text): the stub, each mistake (its first variant
    in answers.MISTAKES), the unexplained wrong answers, the real chunk last."""
    out = [("the stub", None, stubs.stub(catalogue.exercise(name)))]
    first = {m: e for n, m, e in reversed(answers.MISTAKES) if n == name}     # each mistake's first variant
    out += [(f"mistake {m}", [m], answers.answer(name, e)) for m, e in reversed(first.items())]
    out += [("unexplained", [], answers.answer(n, e)) for n, e in answers.UNEXPLAINED if n == name]
    return out + [("the real chunk", [], answers.answer(name, []))]


@pytest.mark.parametrize("name", NEW)
def test_the_new_lesson_gives_the_verdicts_and_hints_of_exercise_check(browser, page_url, tmp_path, name):
    page = open_lesson(browser, page_url, name)
    assert page.evaluate("document.getElementById('editor').value") == stubs.stub(catalogue.exercise(name))
    menu = page.evaluate("[...document.getElementById('lesson').options].map(o => o.value)")
    assert name in menu
    seen = []
    for label, mistakes, text in texts(name):
        got = page.evaluate(TYPE_AND_CHECK + f"({json.dumps(text)})")
        cli = exercise_check(tmp_path, name, text)
        step = next(s for s in cli["steps"] if s["name"] == "samples")
        assert got["banner"] == "", (label, got["banner"])
        assert got["passed"] == cli["samples"]["passed"] == step["passed"], (label, got, step)
        if name not in samples.STAGES:     # a stage's words: the page compares with the chapter's program
            assert got["text"] == step["lines"][0], (label, got["text"], step["lines"][0])
        assert got["mistakes"] == cli["samples"]["mistakes"], (label, got["mistakes"], cli["samples"])
        assert got["hints"] == [f"hint: {h}" for h in cli["samples"]["hints"]], (label, got["hints"])
        if mistakes is not None:
            assert got["mistakes"] == mistakes, (label, got["mistakes"])
        seen.append((label, got["passed"], cli["passed"]))
    assert [p for _, p, _ in seen] == [False] * (len(seen) - 1) + [True], seen
    assert seen[-1][2], "the real chunk passes the whole check, renders too"
    assert sum(label.startswith("mistake ") for label, _, _ in seen) >= 4
    assert not PG.console_problems(page.console()), page.console()
    page.close()
