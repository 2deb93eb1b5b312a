"""Every HTML page shadelab writes comes from the templates of src/shadelab/templates through the one
environment made there (shadelab.templates): autoescaped, a value escaped unless it is Markup, a
missing value an error; no module builds a page or escapes HTML by hand, and every template the
code names is there (and every one there is named)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import jinja2
import pytest
from markupsafe import Markup

from shadelab import templates

SRC = Path(__file__).resolve().parent.parent / "src" / "shadelab"
# modules that still escape HTML text themselves (shadelab.teach.mathml: MathML's words and
# operators), each to go through shadelab.templates.escape
PENDING_ESCAPES: set = set()


def python_modules():
    return sorted(p for p in SRC.rglob("*.py") if "templates" not in p.relative_to(SRC).parts)


def test_a_value_is_escaped_in_text_and_attributes_and_markup_is_not():
    page = templates.environment().from_string('<a title="{{ x }}">{{ x }}</a>{{ made }}{{ n }}').render(
        x="<b>\"it's\" &</b>", made=Markup("<i>MathML</i>"), n=None)
    text = "&lt;b&gt;&quot;it&#x27;s&quot; &amp;&lt;/b&gt;"
    assert page == f'<a title="{text}">{text}</a><i>MathML</i>None'


def test_a_missing_value_is_an_error_not_an_empty_string():
    with pytest.raises(jinja2.UndefinedError):
        templates.environment().from_string("<p>{{ nothing }}</p>").render()
    with pytest.raises(jinja2.UndefinedError):
        templates.environment().from_string("<p>{{ row.nothing }}</p>").render(row={})


def test_every_template_file_is_autoescaped_by_the_one_environment():
    env = templates.environment()
    assert env is templates.environment() and env.autoescape is True
    glsl = templates.macro("site-blocks.html", "glsl")("<x>.glsl", "a < b && c > \"d\"")
    assert isinstance(glsl, Markup)
    assert str(glsl) == ('<div class="where">glsl/&lt;x&gt;.glsl</div><pre><code class="glsl">'
                         "a &lt; b &amp;&amp; c &gt; &quot;d&quot;</code></pre>")


def test_no_module_escapes_html_or_holds_a_page_of_its_own():
    """html.escape and markupsafe's escape are called by shadelab.templates only; no Python string
    in src/ is an HTML document (<!DOCTYPE, <html): the templates are; and Jinja2's Environment and
    Template are made in shadelab.templates only."""
    found = []
    for path in python_modules():
        rel, text = path.relative_to(SRC).as_posix(), path.read_text()
        if not re.search(r"escape|jinja2|doctype|<html", text, re.I):
            continue
        tree = ast.parse(text)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr == "escape" and getattr(node.value, "id", "") in (
                    "html", "markupsafe") and rel not in PENDING_ESCAPES:
                found.append(f"{rel}:{node.lineno}: {node.value.id}.escape")
            if isinstance(node, ast.ImportFrom) and node.module in ("html", "markupsafe", "jinja2") and any(
                    a.name in ("escape", "Environment", "Template") for a in node.names):
                found.append(f"{rel}:{node.lineno}: from {node.module} import escape/Environment/Template")
            if isinstance(node, ast.Attribute) and node.attr in ("Environment", "Template") and getattr(
                    node.value, "id", "") == "jinja2":
                found.append(f"{rel}:{node.lineno}: jinja2.{node.attr}")
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and re.search(
                    r"<!doctype|<html[\s>]", node.value, re.I):
                found.append(f"{rel}:{node.lineno}: an HTML document in a string")
    assert found == []
    for rel in PENDING_ESCAPES:                      # still pending: each entry goes when its module is done
        assert "html.escape" in (SRC / rel).read_text(), f"{rel} escapes through the templates now: take it out"


def test_every_template_named_in_the_code_is_there_and_every_one_there_is_named():
    named = set()
    for path in python_modules():
        for m in re.finditer(r"templates\.(?:render|macro)\(\s*\"([^\"]+)\"", path.read_text()):
            named.add(m.group(1))
    env = templates.environment()
    included = set()
    for name in env.list_templates():
        included |= set(re.findall(r"\{%-?\s*(?:include|extends|from|import)\s+\"([^\"]+)\"",
                                   (templates.HERE / name).read_text()))
    present = {p.name for p in templates.HERE.iterdir() if p.suffix in (".html", ".css")}
    assert named and named <= present, sorted(named - present)
    assert present == named | included, sorted(present - named - included)
