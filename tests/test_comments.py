"""No comment carries a measurement: a figure goes stale in a comment; it belongs in a test, a
benchmark or the CHANGELOG. The comments of src/, glsl/ and tests/ (# in Python, // and /* */ in
GLSL and JavaScript) are read and matched against the most reliable shapes of a measured figure;
a limit, a goal or a spec's number ("at most 33 ms", "under 1 MiB", "#version 330 core") is none.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

import pytest

from helpers import ROOT

NUM = r"\d+(?:\.\d+)?"
UNIT = r"(?:ms|µs|us|ns|s|sec|seconds?|min|minutes?|%|[KMG]iB|[KMG]B|x|×)"
MEASUREMENTS = {
    "a measured figure": re.compile(r"\bmeasured\b(?:\s+(?:here|when written|today|then|last time|on [\w -]+))?"
                                    r"\s*(?::|\s+(?:at\s+|about\s+|as\s+)?[<>=≤≥~≈]*\s*\d)", re.I),
    "a speed-up": re.compile(rf"\b{NUM}\s?(?:x|×|times)\s+(?:faster|slower|quicker|smaller|larger)\b", re.I),
    "a figure before and after": re.compile(rf"\b{NUM}\s?{UNIT}\s*(?:->|→|to)\s*{NUM}\s?{UNIT}(?!\w)"),
    "a machine": re.compile(r"\b\d+-core (?:machine|box|laptop)\b|\b(?:\d+|two|four|eight) shared cores\b"
                            r"|\bmy (?:laptop|machine)\b", re.I),
    "an approximate figure": re.compile(rf"\b(?:about|around|roughly|approximately)\s+{NUM}\s?{UNIT}(?!\w)", re.I),
    "a renderer's figure": re.compile(rf"\b(?:softpipe|llvmpipe|swiftshader|osmesa|egl|nvidia|chromium|numpy|gl|legacy"
                                      rf"|pyrender|analytic)\s*:\s*{NUM}\s?(?:%|ms|s)(?!\w)", re.I),
    "a timing": re.compile(rf"\b(?:took|takes|taking|spent|spends|ran in|runs in|in about)\s+~?{NUM}\s?"
                           r"(?:ms|s|sec|seconds?|min|minutes?)(?!\w)", re.I),
}
SOURCES = ("src", "glsl", "tests")
C_LIKE = {".glsl", ".vert", ".frag", ".js", ".c"}


def python_comments(text: str):
    """(line, text) of each # comment, as Python's tokenizer finds them (not a # inside a string)."""
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.COMMENT:
            yield tok.start[0], tok.string[1:]


def c_comments(text: str):
    """(line, text) of each // and /* */ comment of GLSL or JavaScript, outside string literals."""
    i, n, line = 0, len(text), 1
    while i < n:
        c = text[i]
        if c in "\"'`":
            j = i + 1
            while j < n and text[j] != c and (c == "`" or text[j] != "\n"):
                j += 2 if text[j] == "\\" else 1
            line += text.count("\n", i, j + 1)
            i = j + 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            yield line, text[i + 2:j]
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j
            for k, part in enumerate(text[i + 2:j].split("\n")):
                yield line + k, part
            line += text.count("\n", i, j)
            i = j + 2
        else:
            line += c == "\n"
            i += 1


def source_files() -> list[Path]:
    return sorted(p for d in SOURCES for p in (ROOT / d).rglob("*")
                  if p.is_file() and (p.suffix == ".py" or p.suffix in C_LIKE) and "__pycache__" not in p.parts)


def measurements(comment: str) -> list[str]:
    return [name for name, pattern in MEASUREMENTS.items() if pattern.search(comment)]


def hits(path: Path) -> list[str]:
    """path:line: what: comment, for each comment of the file that carries a measurement."""
    text = path.read_text(encoding="utf-8", errors="replace")
    if path.suffix == ".py":
        lines = (line[line.index("#"):] for line in text.splitlines() if "#" in line)
        if not any(measurements(line) for line in lines):       # most files: tokenized only if one may
            return []
        found = python_comments(text)
    else:
        found = c_comments(text)
    return [f"{path.relative_to(ROOT)}:{line}: {what}: {comment.strip()}"
            for line, comment in found for what in measurements(comment)]


def test_no_comment_carries_a_measurement():
    hits_ = [hit for path in source_files() for hit in hits(path)]
    assert not hits_, "a measurement in a comment (state what the code does and why; a figure belongs in " \
                     "a test, a benchmark or the CHANGELOG):\n" + "\n".join(hits_)


@pytest.mark.parametrize("comment", [
    "softpipe: 0.36%",
    "the outline error drops by about 23%",
    "tests of a second or more in this process (on this 2-core machine)",
    "Issue 6, done when: >= 99.5% of pixels within 2/255 (measured: 100% within 1/255).",
    "measured 4.5-4.9 bytes per pixel per frame",
    "the atlas cards' check 31 s to 4 s",
    "a channel at a time: 4x faster than copying 3 of every 4 bytes",
    "the whole suite takes 240 s here",
    "a timed bar goes red with the machine's other work (2 shared cores)",
])
def test_a_measured_figure_is_caught(comment):
    assert measurements(comment), comment


@pytest.mark.parametrize("comment", [
    "the whole suite must stay under 20 minutes on 2 cores",
    "the issue's: a slider redraws in at most 33 ms at 512 x 512",
    "#version 330 core (glsl/)",
    "a scene file is read whole up to 1 MiB",
    "a write past 16 KiB fails with EFBIG",
    "the measured drift rows, or as the manifest holds them",
    "a slow writer (20 ms a frame) must not hold the render loop",
    "Issue 6, done when: >= 99.5% of pixels within 2/255",
])
def test_a_limit_a_goal_or_a_spec_is_no_measurement(comment):
    assert not measurements(comment), (comment, measurements(comment))


def test_the_comments_are_read_in_each_language():
    py = 'x = "# not a comment"  # one\n# two\n'
    assert list(python_comments(py)) == [(1, " one"), (2, " two")]
    js = 'const u = "file://here"; // one\nlet s = `a ${b} // not`;\n/* two\n   three */ f(); // four\n'
    assert list(c_comments(js)) == [(1, " one"), (3, " two"), (4, "   three "), (4, " four")]
    files = {p.suffix for p in source_files()}
    assert {".py", ".glsl", ".js"} <= files, files
