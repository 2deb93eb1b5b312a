"""The job summary and the workflow commands of an image run (shadelab.qa.summary), from real
comparisons of small pictures: the table holds each failing comparison's figures, largest
difference first, and its command; a name or reason that holds Markdown's or a workflow
command's special characters stays inside its cell or its line. (The image run's own summary
and annotations, from a broken reference: test_images.py's nested run.)"""

from __future__ import annotations

import numpy as np

from shadelab.qa import compare as C
from shadelab.qa import summary


def row(name: str, a: np.ndarray, b: np.ndarray, command: str = "shadelab render sphere") -> dict:
    c = C.compare_bufs(C.buf_from_array(a), C.buf_from_array(b), C.Thresholds(), flip=True)
    return {"name": name, "verdict": c.verdict, "reason": c.reason, "command": command, "figures": c.to_json(),
            "file": f"reference_images/{name}.png"}


def pictures(step: int, at=(5, 3)):
    a = np.full((8, 10, 3), 100, np.uint8)
    b = a.copy()
    b[at[1], at[0]] = 100 + step
    return a, b


def test_the_summary_tables_the_failing_ones_largest_first_with_their_figures():
    rows = [row("same", *pictures(0)), row("small", *pictures(3, (1, 2))), row("large", *pictures(51, (7, 6)))]
    text = summary.markdown(rows, "shadelab image tests", "exact", "this run's renderer is the references'")
    lines = text.splitlines()
    assert lines[0] == "## shadelab image tests: FAIL"
    assert lines[2] == ("**exact mode**: this run's renderer is the references'. 1 of 3 references passed, 2 failed "
                        "(largest difference first). The rule: a pixel more than 0.000255/255 off fails, 0% may.")
    table = [line for line in lines if line.startswith("| ") and not line.startswith("| reference")]
    assert table == [
        "| large | 1 (1.25%) | 51.0/255 at (7, 6) | " + summary.figures(rows[2]["figures"])["flip"]
        + " | `shadelab render sphere` |",
        "| small | 1 (1.25%) | 3.0/255 at (1, 2) | " + summary.figures(rows[1]["figures"])["flip"]
        + " | `shadelab render sphere` |"]
    assert summary.markdown(rows[:1], "t").splitlines()[:3] == ["## t: PASS", "", "1 of 1 references passed."]


def test_rules_that_differ_between_rows_are_in_each_row():
    a, b = pictures(9)
    rows = [row("strict", a, b)]
    c = C.compare_bufs(C.buf_from_array(a), C.buf_from_array(b), C.Thresholds(fail=2 / 255))
    rows.append({**rows[0], "name": "loose", "reason": c.reason, "figures": c.to_json()})
    text = summary.markdown(rows, "t")
    assert "The rule:" not in text
    assert "| strict | 1 (1.25%): a pixel more than 0.000255/255 off fails, 0% may |" in text
    assert "| loose | 1 (1.25%): a pixel more than 2/255 off fails, 0% may |" in text


def test_a_comparison_without_figures_has_dashes():
    c = C.compare_bufs(C.buf_from_array(np.zeros((4, 4, 3), np.uint8)), C.buf_from_array(np.zeros((4, 5, 3), np.uint8)),
                       C.Thresholds())
    r = {"name": "sizes", "verdict": "fail", "reason": c.reason, "command": "x", "figures": c.to_json()}
    assert "| sizes | different sizes: A is 4x4, B is 5x4 | - | - | `x` |" in summary.markdown([r], "t")
    assert summary.annotations([r]) == ["::error title=image sizes differs from its reference::"
                                        "different sizes: A is 4x4, B is 5x4"]


def test_special_characters_stay_in_their_cell_and_their_line():
    r = row("a|b<i>", *pictures(9))
    r["reason"] = "two\nlines, 100% | off"
    r["command"] = "shadelab `render` a|b"
    r["file"] = "refs/a,b:c.png"
    line = [x for x in summary.markdown([r], "t").splitlines() if x.startswith("| a")][0]
    assert line.startswith("| a\\|b&lt;i&gt; | 1 (1.25%) | 9.0/255 at (5, 3) |")
    assert line.endswith("| `shadelab render a\\|b` |")
    (error,) = summary.annotations([r])
    assert "\n" not in error
    assert error.startswith("::error file=refs/a%2Cb%3Ac.png,title=image a|b<i> differs from its reference::")
    assert error.split("::", 2)[2].startswith("two lines, 100%25 | off; largest difference 9.0/255 at (5, 3)")
    r["figures"] = {}                       # no figures: the reason is in the row, in its cell
    line = [x for x in summary.markdown([r], "t").splitlines() if x.startswith("| a")][0]
    assert line == "| a\\|b&lt;i&gt; | two lines, 100% \\| off | - | - | `shadelab render a\\|b` |"


def test_the_summary_goes_to_the_file_given_or_is_appended_to_the_step_summary(tmp_path, monkeypatch):
    rows = [row("large", *pictures(51))]
    monkeypatch.delenv(summary.STEP_SUMMARY_ENV, raising=False)
    assert summary.write(rows, None, "t") is None
    given = tmp_path / "summary.md"
    given.write_text("old\n")
    assert summary.write(rows, given, "t") == given
    assert given.read_text() == summary.markdown(rows, "t")
    step = tmp_path / "step.md"
    step.write_text("an earlier step's summary\n")
    monkeypatch.setenv(summary.STEP_SUMMARY_ENV, str(step))
    assert summary.write(rows, None, "t") == step
    assert step.read_text() == "an earlier step's summary\n" + summary.markdown(rows, "t")
