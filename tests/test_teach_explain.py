"""The chapter's equations mapped to lines: every equation has a tagged line on the GLSL, NumPy and
fixed-function GL sides (where fixed-function GL has no such thing, the equation says why, and no GL
line claims it); every tag names a known equation; shadelab explain and shadelab docs print them.
(The site in headless Chromium: tests/test_docs.py and tests/test_teach_browser.py.)"""

import re

import pytest

from shadelab.cli.main import main
from shadelab.teach import explain as X

IDS = [e.id for e in X.EQUATIONS]


@pytest.fixture(scope="module")
def tags():
    return X.scan()


@pytest.mark.parametrize("eq", IDS)
def test_every_equation_has_a_line_on_every_side(tags, eq):
    e = next(x for x in X.EQUATIONS if x.id == eq)
    sides = tags.get(eq, {})
    assert sides.get("GLSL"), f"{eq}: no GLSL line carries @eq {eq}"
    assert sides.get("NumPy"), f"{eq}: no NumPy line carries @eq {eq}"
    if e.gl_none:
        assert not sides.get("GL"), f"{eq} says fixed-function GL has none, yet a GL line claims it"
    else:
        assert sides.get("GL"), f"{eq}: no GL call in the legacy backend carries @eq {eq}"
        assert all("GL" in x.code for x in sides["GL"]), sides["GL"]      # a GL or GLU call


def test_the_glsl_side_covers_the_chunks_a_student_reads(tags):
    for eq in IDS:
        assert any(x.file.startswith("glsl/chunks/") for x in tags[eq]["GLSL"]), eq


def test_every_tag_names_a_known_equation(tags):
    assert set(tags) <= set(IDS), set(tags) - set(IDS)


def test_tagged_lines_are_code_not_comments(tags):
    for eq, sides in tags.items():
        for lines in sides.values():
            for x in lines:
                assert x.code.strip(), f"{x.file}:{x.line} carries @eq {eq} on a line with no code"


def test_the_legacy_backend_refuses_what_fixed_function_gl_lacks():
    from shadelab.backends import get_backend
    from shadelab.errors import UsageError
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides
    legacy = get_backend("legacy", "egl")
    for ov in ({"shading": "phong"}, {"specular_model": "phong"}):       # 5.4 and 5.2.R say so
        with pytest.raises(UsageError):
            legacy.render(build_frame(with_overrides(load_scene("sphere"), width=8, height=8, **ov)))


def test_explain_prints_the_formula_and_its_lines(capsys):
    assert main(["explain", "5.2"]) == 0
    out = capsys.readouterr().out
    assert "5.2.H" in out and "5.2.R" in out and "5.1.1" not in out
    assert re.search(r"glsl/chunks/specular_blinn\.glsl:\d+\n\s+vec3 H = normalize\(L \+ V\);", out), out
    assert "lighting.py:" in out and "backends/legacy.py:" in out and "GL: none:" in out
    assert main(["explain", "9.9"]) == 2


def test_docs_writes_one_static_page(tmp_path, capsys):
    assert main(["docs", "-o", str(tmp_path)]) == 0
    page = (tmp_path / X.DOCS_PAGE).read_text()
    assert page.count("<math") == len(IDS) and page.count('class="equation"') == len(IDS)
    assert not re.search(r'(src|href)="(https?:)?//', page), "the page must not reach the network"


def test_lambert_is_written_as_the_code_computes_it():
    e = next(x for x in X.EQUATIONS if x.id == "5.1.1")
    assert "max(N.L, 0)" in e.text and r"\max(N \cdot L, 0)" in e.tex
    assert '<mi mathvariant="normal">max</mi>' in e.mathml


def test_explain_puts_the_students_lines_first_and_names_the_others(capsys):
    assert main(["explain", "5.1.1"]) == 0
    out = capsys.readouterr().out
    glsl = out.split("GLSL:")[1].split("NumPy:")[0]
    assert glsl.index("glsl/chunks/lambert.glsl") < glsl.index("glsl/exact/")
    assert re.search(r"glsl/exact/\S+:\d+  \(the exact profile", glsl), glsl
    assert main(["explain", "5.3"]) == 0
    numpy_side = capsys.readouterr().out.split("NumPy:")[1].split("GL:")[0]
    first = numpy_side.strip().splitlines()[0]
    assert "rasterizer/" in first and "interpolation" not in first     # the lighting step, first
    assert "(the rasterizer's interpolation)" in numpy_side
