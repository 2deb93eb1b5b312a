"""A student's file, read once and refused before anything runs.

`shadelab exercise check` reads DIR/NAME.glsl here, in the command's own process, and hands the
text to the check (shadelab.teach.check): a file that is no GLSL text, or that holds a directive
the programs it is spliced into must give themselves, is the command's error (exit 2), one line.
"""

from __future__ import annotations

import bisect
import itertools
import os
import re
import stat
from pathlib import Path

from shadelab.errors import UsageError
from shadelab.teach.catalogue import Exercise

MAX_BYTES = 1 << 20          # a student's file at most (docs/student-guide.md, Limits)
# the directives a student's chunk may not hold, and why (GLSL ES 3.00 3.4)
DIRECTIVES = {
    "version": "the programs your file is spliced into give their own #version (330 core, 300 es)",
    "extension": "the programs your file is spliced into need no extension",
    "line": "#line renumbers the lines the compilers name, so their errors would no longer point into your file",
}
_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*(\w+)", re.M)
_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)


def read_student(ex: Exercise, folder: Path) -> tuple[Path, str]:
    """(path, text) of DIR/NAME.glsl, or UsageError before anything runs: not a regular file (a
    directory or FIFO: opened with O_NONBLOCK, so a FIFO with no writer cannot block), over
    MAX_BYTES, not UTF-8, a NUL byte, or a #version, #extension or #line line."""
    path = folder / f"{ex.name}.glsl"
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise UsageError(f"{path} does not exist (shadelab exercise start {ex.name} {folder} writes it)") from None
    except OSError as e:
        raise UsageError(f"{path}: cannot read it ({e.strerror})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = "a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode) else \
                "not a regular file"
            raise UsageError(f"{path} is {kind}: the exercise is a GLSL text file")
        if st.st_size > MAX_BYTES:
            raise UsageError(f"{path} has {st.st_size} bytes: a student's file may have at most {MAX_BYTES} (1 MiB)")
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as e:
        raise UsageError(f"{path}: cannot read it ({e.strerror})") from None
    finally:
        os.close(fd)
    if len(data) > MAX_BYTES:
        raise UsageError(f"{path} has more than {MAX_BYTES} bytes: a student's file may have at most {MAX_BYTES} "
                         "(1 MiB)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise UsageError(f"{path}:{line}: not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start})") from None
    if "\0" in text:
        line = text.count("\n", 0, text.index("\0")) + 1
        raise UsageError(f"{path}:{line}: a NUL byte: a shader is text, and GL ends a string at its first NUL")
    refused = directive(text)
    if refused:
        line, name = refused
        raise UsageError(f"{path}:{line}: a #{name} line: {DIRECTIVES[name]}; remove it")
    return path, text


def directive(text: str) -> tuple[int, str] | None:
    """(line, name) of the first refused directive (DIRECTIVES) as GLSL's preprocessor finds it
    (GLSL ES 3.00 3.1-3.4): lines spliced at a backslash-newline first, then comments blanked
    (to spaces of the same length, so positions keep their lines)."""
    pieces = text.replace("\r\n", "\n").replace("\r", "\n").split("\\\n")
    joined = "".join(pieces)
    spliced = list(itertools.accumulate(len(x) for x in pieces[:-1]))   # where a newline was removed
    plain = _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), joined)
    for m in _DIRECTIVE.finditer(plain):
        if m.group(1) in DIRECTIVES:
            at = m.start(1)
            return plain.count("\n", 0, at) + bisect.bisect_right(spliced, at) + 1, m.group(1)
    return None
