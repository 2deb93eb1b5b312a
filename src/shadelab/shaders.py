"""Load the GLSL programs from glsl/ (the one source of truth), resolving #include.

GLSL has no #include; like three.js's shader chunks we splice `#include "chunks/x.glsl"`
in at load time, each chunk once per program. In a wheel glsl/ ships as shadelab/glsl;
in a source checkout it is the repository's top-level glsl/.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')

# program name -> (vertex shader, fragment shader)
PROGRAMS = {
    "gouraud": ("gouraud.vert", "gouraud.frag"),
    "phong": ("phong.vert", "phong.frag"),
    "phong_unnormalised": ("phong.vert", "phong_unnormalised.frag"),   # a debug switch (the atlas)
    "flat": ("flat.vert", "flat.frag"),
    "unlit": ("unlit.vert", "unlit.frag"),
    "shadow": ("shadow.vert", "unlit.frag"),
}


def glsl_dir() -> Path:
    here = Path(__file__).resolve().parent
    for candidate in (here / "glsl", here.parent.parent / "glsl"):
        if (candidate / "chunks").is_dir():
            return candidate
    raise FileNotFoundError("the glsl/ shader directory is missing from this installation")


@cache
def source(name: str) -> str:
    """The full text of one shader file with its includes spliced in."""
    root = glsl_dir()
    seen: set[str] = set()

    def expand(rel: str) -> list[str]:
        out = []
        for line in (root / rel).read_text().splitlines():
            m = _INCLUDE.match(line)
            if m:
                inc = m.group(1)
                if inc not in seen:
                    seen.add(inc)
                    out.extend(expand(inc))
            else:
                out.append(line)
        return out

    return "\n".join(expand(name)) + "\n"


def program_sources(program: str) -> tuple[str, str]:
    vert, frag = PROGRAMS[program]
    return source(vert), source(frag)
