"""Load the GLSL programs from glsl/ (the one source of truth), resolving #include.

GLSL has no #include; like three.js's shader chunks we splice `#include "chunks/x.glsl"`
in at load time, each chunk once per program stage. Include lists are flat: a program stage
(glsl/NAME.vert, NAME.frag, glsl/harness/) names every chunk it uses, in order, and a chunk
includes nothing. In a wheel glsl/ ships as shadelab/glsl; in a source checkout it is the
repository's top-level glsl/.

A stage is assembled as

    glsl/preludes/DIALECT.glsl     the #version line (and, for GLSL ES, the precisions)
    glsl/preludes/STAGE.glsl       #define VERTEX_STAGE or FRAGMENT_STAGE
    glsl/NAME.vert | NAME.frag     the stage's file, its #includes spliced in

and every included path is looked up, first hit wins, in

    overrides (a student's file, shadelab exercise check)
    glsl/exact/PATH                the exact profile's version of a piece (Mesa's sum)
    glsl/DIALECT/PATH              a dialect's own version of a piece (say, one 330-only line)
    glsl/PATH                      the chunks a student reads

A path that starts with a layer (`exact/...`, `es300/...`) is that layer's addition: spliced
where the layer is in force and nothing elsewhere, so the chunks a student reads hold no piece
that exists only for Mesa's exactness or for one dialect.

The "plain" profile is the chapter's equations as written; the "exact" profile (what the gl
backend renders, so that it equals real fixed-function GL) adds the files in glsl/exact/.
Each assembled stage keeps where every one of its lines came from (`Shader.origins`), so a
compiler's `0:LINE` is reported as `chunks/lambert.glsl:LINE` (`map_log`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from shadelab.errors import UsageError

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
# a compiler log's source position: Mesa "0:12(5): error", glslang and ANGLE "ERROR: 0:12: ..."
_LOG_LINE = re.compile(r"(?<![\w.:/])0:(\d+)\b")

# program name -> (vertex shader, fragment shader)
PROGRAMS = {
    "gouraud": ("gouraud.vert", "gouraud.frag"),
    "phong": ("phong.vert", "phong.frag"),
    "phong_unnormalised": ("phong.vert", "phong_unnormalised.frag"),   # a debug switch (the atlas)
    "flat": ("flat.vert", "flat.frag"),
    "unlit": ("unlit.vert", "unlit.frag"),
    "shadow": ("shadow.vert", "shadow.frag"),
}
DEBUG_PROGRAMS = ("phong_unnormalised",)
STAGES = ("vertex", "fragment")
DIALECTS = ("330", "es300")          # GLSL 3.30 core (Mesa, desktop GL); GLSL ES 3.00 (WebGL2)
PROFILES = ("plain", "exact")        # the chapter's equations; + Mesa's fixed-function exactness
EXACT_DIR = "exact"


class ShaderError(UsageError):
    """A program that does not compile or link; the message names chunk files and lines."""


@cache
def glsl_dir() -> Path:
    here = Path(__file__).resolve().parent
    for candidate in (here / "glsl", here.parent.parent / "glsl"):
        if (candidate / "chunks").is_dir():
            return candidate
    raise FileNotFoundError("the glsl/ shader directory is missing from this installation")


@dataclass(frozen=True)
class Shader:
    """One assembled stage: its text and, for each of its lines, (file, line) it came from."""
    text: str
    origins: tuple          # ((path relative to glsl/ or an override's label, 1-based line), ...)
    files: tuple            # the files spliced in, in order (preludes first)

    def origin(self, line: int) -> tuple[str, int]:
        """(file, line) of the assembled text's 1-based line."""
        if 1 <= line <= len(self.origins):
            return self.origins[line - 1]
        return ("?", line)


def layers(dialect: str, profile: str) -> list[str]:
    """The overlay folders in force, first hit wins: the exact profile's, then the dialect's."""
    return ([EXACT_DIR] if profile == "exact" else []) + [dialect]


def resolve(rel: str, dialect: str = "330", profile: str = "exact", overrides: dict | None = None,
            root: Path | None = None) -> tuple[str, str] | None:
    """(label, text) of one glsl/ path under the lookup rule above; None for a layer's addition
    where that layer is not in force."""
    root = root or glsl_dir()
    if overrides and rel in overrides:
        label, text = overrides[rel]
        return label, text
    in_force, head = layers(dialect, profile), rel.split("/", 1)[0]
    if head in (EXACT_DIR, *DIALECTS) and head not in in_force:
        return None
    for layer in in_force + [""]:
        p = root / layer / rel if layer else root / rel
        if p.is_file():
            return p.relative_to(root).as_posix(), p.read_text()
    raise FileNotFoundError(f"glsl/{rel} is missing (included by a shader)")


def includes(text: str) -> list[str]:
    """The paths a file's #include lines name, in order."""
    return [m.group(1) for m in map(_INCLUDE.match, text.splitlines()) if m]


def assemble(name: str, stage: str | None, dialect: str = "330", profile: str = "exact",
             overrides: dict | None = None, root: Path | None = None) -> Shader:
    """The stage file `name` with its prelude and its includes spliced in (stage None: no
    prelude, the file alone with what it includes)."""
    if dialect not in DIALECTS:
        raise UsageError(f"unknown GLSL dialect {dialect!r} (choose from {', '.join(DIALECTS)})")
    if profile not in PROFILES:
        raise UsageError(f"unknown profile {profile!r} (choose from {', '.join(PROFILES)})")
    root = root or glsl_dir()
    lines: list[str] = []
    origins: list[tuple[str, int]] = []
    files: list[str] = []
    seen: set[str] = set()

    def splice(rel: str, included: bool) -> None:
        found = resolve(rel, dialect, profile, overrides, root)
        if found is None:
            return
        label, text = found
        files.append(label)
        for k, line in enumerate(text.splitlines(), 1):
            m = _INCLUDE.match(line)
            if m and included:
                raise ShaderError(f"{label}:{k}: a chunk includes nothing (#include \"{m.group(1)}\"): the "
                                  "program names every chunk it uses, in order")
            if m:
                if m.group(1) not in seen:
                    seen.add(m.group(1))
                    splice(m.group(1), True)
            else:
                lines.append(line)
                origins.append((label, k))

    if stage is not None:
        splice(f"preludes/{dialect}.glsl", False)
        splice(f"preludes/{stage}.glsl", False)
    seen.add(name)
    splice(name, False)
    return Shader("\n".join(lines) + "\n", tuple(origins), tuple(files))


@cache
def _cached(program: str, dialect: str, profile: str) -> tuple[Shader, Shader]:
    vert, frag = PROGRAMS[program]
    return assemble(vert, "vertex", dialect, profile), assemble(frag, "fragment", dialect, profile)


def program_shaders(program: str, dialect: str = "330", profile: str = "exact",
                    overrides: dict | None = None) -> tuple[Shader, Shader]:
    """(vertex, fragment) Shader of a program; overrides = {glsl path: (label, text)}."""
    if program not in PROGRAMS:
        raise UsageError(f"unknown program {program!r} (choose from {', '.join(PROGRAMS)})")
    if not overrides:
        return _cached(program, dialect, profile)
    vert, frag = PROGRAMS[program]
    return (assemble(vert, "vertex", dialect, profile, overrides),
            assemble(frag, "fragment", dialect, profile, overrides))


def program_sources(program: str, dialect: str = "330", profile: str = "exact") -> tuple[str, str]:
    """(vertex, fragment) text of a program, ready to compile."""
    vert, frag = program_shaders(program, dialect, profile)
    return vert.text, frag.text


_LOCAL = re.compile(r"\b(?:bool|int|float|[biu]?vec[234]|mat[234])\s+(\w+)")   # a parameter or local
_TOP_NAME = re.compile(r"(\w+)\s*[(;=\[{]")     # the name a top-level declaration gives a stage
_IDENTIFIER = re.compile(r"\b[A-Za-z_]\w*\b")


def _code(text: str) -> str:
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def _declared_at_top(text: str) -> set[str]:
    """The names a chunk gives the rest of a stage: its structs, functions, uniforms, varyings
    and constants (declared at the start of a line; bodies and members are indented)."""
    return {m.group(1) for line in _code(text).splitlines() if line[:1].isalpha() for m in [_TOP_NAME.search(line)]
            if m}


def chunk(name: str, dialect: str = "330", profile: str = "plain") -> Shader:
    """One chunk (`lambert` or `chunks/lambert.glsl`) with the chunks it needs, no prelude: the
    piece to paste into a shader of one's own. It needs a chunk that declares a name it uses
    (and what that one needs); they come in the order the first program naming it lists them."""
    rel = name if "/" in name or name.endswith(".glsl") else f"chunks/{name}.glsl"
    try:
        found = resolve(rel, dialect, profile)
    except FileNotFoundError:
        found = None
    if found is None:
        raise UsageError(f"no chunk {name!r} in glsl/ (shadelab shaders --list names them)")
    lists = (includes(resolve(f, dialect, profile)[1]) for pair in PROGRAMS.values() for f in pair)
    listed = next((names[:names.index(rel)] for names in lists if rel in names), [])
    texts = {r: t for r in listed if (t := resolve(r, dialect, profile)) is not None}
    provides = {r: _declared_at_top(t[1]) for r, t in texts.items()}
    needed, wanted = set(), [found[1]]
    while wanted:
        text = _code(wanted.pop())
        used = set(_IDENTIFIER.findall(text)) - {m.group(1) for m in _LOCAL.finditer(text)}
        for r, names in provides.items():
            if r not in needed and used & names:
                needed.add(r)
                wanted.append(texts[r][1])
    pieces = [r for r in listed if r in needed] + [rel]
    body = "\n".join(f'#include "{r}"' for r in pieces) + "\n"
    pasted = assemble("--chunk", None, dialect, profile, {"--chunk": ("--chunk", body)})
    return Shader(pasted.text, pasted.origins, pasted.files[1:])


def chunk_names() -> list[str]:
    return sorted(p.stem for p in (glsl_dir() / "chunks").glob("*.glsl"))


def map_log(log: str, shader: Shader) -> str:
    """A compiler log with each `0:LINE` of the assembled text replaced by `file:LINE`."""
    def sub(m: re.Match) -> str:
        f, k = shader.origin(int(m.group(1)))
        return f"{f}:{k}"
    return _LOG_LINE.sub(sub, log)


def map_program_log(log: str, vert: Shader, frag: Shader) -> str:
    """moderngl's error text, whose sections are headed `vertex_shader` / `fragment_shader`."""
    out, current = [], None
    for line in log.splitlines():
        head = line.strip()
        if head in ("vertex_shader", "fragment_shader"):
            current = vert if head == "vertex_shader" else frag
        out.append(map_log(line, current) if current is not None else line)
    return "\n".join(out)
