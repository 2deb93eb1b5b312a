"""A plain name: the rule for every string read from an input file (a scene, a mesh, a manifest, a
bench table) that becomes part of a file name. One path component that names a file in the
folder it is joined to, nothing more."""

from __future__ import annotations

import unicodedata

from shadelab.errors import UsageError

MAX_NAME = 100             # characters of a plain name (NAME.png and its temporary stay under NAME_MAX)
MAX_NAME_BYTES = 200       # its UTF-8 bytes: Linux's NAME_MAX is 255 bytes, the temporary adds 18
CONTROL = ("Cc", "Cf", "Zl", "Zp")   # Unicode categories no name or path from a file may hold


def name_problem(text: str) -> str:
    """Why `text` is not a plain name (one path component that names a file in the folder it
    is joined to, nothing more), or "" when it is one: non-empty, at most MAX_NAME characters and
    MAX_NAME_BYTES bytes in UTF-8, no / or \\, not starting with . (so never . or ..) or - (an
    option to the next program that reads the name), no control or format characters (Unicode Cc,
    Cf, Zl, Zp: a newline, a NUL, an escape sequence, a right-to-left override)."""
    if not text:
        return "it is empty"
    for sep in ("/", "\\"):
        if sep in text:
            return f"it holds a {sep!r}"
    if text[0] in ".-":
        return f"it starts with {text[0]!r}"
    for ch in text:
        if unicodedata.category(ch) in CONTROL:
            return f"it holds the control character {ch!r}"
    if len(text) > MAX_NAME:
        return f"it has {len(text)} characters, more than {MAX_NAME}"
    if len(text.encode("utf-8")) > MAX_NAME_BYTES:
        return f"it takes {len(text.encode('utf-8'))} bytes in UTF-8, more than {MAX_NAME_BYTES}"
    return ""


def plain_name(text: object, what: str, fix: str = "") -> str:
    """`text` when it is a plain name (name_problem), else UsageError naming `what`, the rule and
    `fix`, what to do. Every string from an input file that becomes part of a file name passes here."""
    if not isinstance(text, str):
        raise UsageError(f"{what} must be a string")
    problem = name_problem(text)
    if problem:
        raise UsageError(f"{what} {text!r} is not a plain name: {problem} (a name is one path component: "
                         f"no / or \\, no leading . or -, no control characters, at most {MAX_NAME} characters)"
                         + (f"; {fix}" if fix else ""))
    return text
