"""Every HTML page shadelab writes comes from the Jinja2 templates in this folder, through the one
environment made here, with autoescaping on: a value a template prints is escaped unless it is
Markup already (the MathML of shadelab.teach.mathml, a block another template rendered).

    report.html, backends.html   the image-test report and the backends side by side (qa.report)
    atlas.html, atlas-card.html  the atlas's page and one card of it (atlas.page)
    site.html, site-blocks.html  a page of the docs site and its equation and GLSL blocks (teach.site)
    mutation.html                the mutation campaign's page (bench.mutation_page)
    student-report.html          the page `shadelab exercise check` writes for a student
    class-page.html              the class page `shadelab exercise grade` writes (teach.classpage)
    playground.html              the playground, one page that holds its CSS, JS and GLSL (teach.playground)
    *.css, *-loaded.html         the pages' styles and the scripts that report what loaded

The templates are files of the package (the wheel ships them) and read nothing but the values
they are given.
"""

from __future__ import annotations

import html
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from markupsafe import Markup

if TYPE_CHECKING:
    import jinja2

HERE = Path(__file__).resolve().parent


def escape(value: object) -> Markup:
    """`value` as HTML text: Markup as it is, anything else through html.escape(str(value),
    quote=True), so that quotes read &quot; and &#x27; on every page (the environment's finalize:
    every {{ value }} of every template passes here)."""
    if isinstance(value, Markup):
        return value
    if hasattr(value, "__html__"):
        return Markup(value.__html__())
    return Markup(html.escape(str(value), quote=True))


@cache
def environment() -> jinja2.Environment:
    """The one environment: templates from this folder, autoescaped, a missing value an error
    (StrictUndefined), block tags on lines of their own leaving no blank line. Jinja2 is imported
    here, by the first page made, not by every command that imports a page's module."""
    import jinja2

    return jinja2.Environment(loader=jinja2.FileSystemLoader(HERE), autoescape=True, finalize=escape,
                              undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                              keep_trailing_newline=True, auto_reload=False)


def render(name: str, **values: object) -> str:
    """The template `name` filled with `values`."""
    return environment().get_template(name).render(**values)


def macro(name: str, macro_name: str):
    """A macro of the template `name`, as a function returning Markup."""
    return getattr(environment().get_template(name).module, macro_name)
