"""The stub `shadelab exercise start NAME` writes, and whether a student's file still holds it.

The stub is the chunk glsl/chunks/NAME.glsl with each function body the exercise asks for
replaced by a TODO (the chapter's formula, shadelab.teach.catalogue) and a return of zero;
phong_shading's is the Gouraud chunk under phong_shading's header and its TODO.
"""

from __future__ import annotations

import re
import textwrap

from shadelab import shaders
from shadelab.teach.catalogue import Exercise

# the first line of a top-level GLSL function, as the chunks write it: type, name, parameters, {
# (the playground's port reads this pattern from the page's data)
FUNCTION_HEADER = re.compile(r"^(\w+)\s+(\w+)\s*\(([^)]*)\)\s*\{\s*$")
STUB_RETURN = {"float": "return 0.0;", "vec3": "return vec3(0.0);", "vec4": "return vec4(0.0);",
               "mat4": "return mat4(0.0);", "void": ""}

PHONG_TODO = """// TODO 5.4: this chunk still lights each vertex and interpolates the colour: Gouraud shading (5.3).
// Phong shading interpolates the normal instead and lights every fragment. Let shade_vertex pass the
// position and the normal on (out vec3 v_P, v_N) and let shade_fragment light the fragment with the
// interpolated normal made unit length again: light0_color(v_P, normalize(v_N))."""


def stub(ex: Exercise) -> str:
    """The chunk with each function body replaced by a stub and its TODO."""
    glsl = shaders.glsl_dir()
    if ex.name == "phong_shading":
        header = [x for x in (glsl / "chunks" / "phong_shading.glsl").read_text().splitlines() if x.startswith("//")]
        body = [x for x in (glsl / "chunks" / "gouraud_shading.glsl").read_text().splitlines()
                if not x.startswith("//")]
        return "\n".join(header + PHONG_TODO.splitlines() + body) + "\n"
    out, skipping = [], False
    for line in (glsl / "chunks" / f"{ex.name}.glsl").read_text().splitlines():
        m = FUNCTION_HEADER.match(line)
        if m and m.group(2) in ex.todo:
            out.append(line)
            out += textwrap.wrap(f"TODO {ex.todo[m.group(2)]}", 96, initial_indent="    // ",
                                 subsequent_indent="    //      ")
            ret = STUB_RETURN.get(m.group(1), "")
            if ret:
                out.append(f"    {ret}")
            skipping = True
            continue
        if skipping:
            if line.startswith("}"):
                skipping = False
                out.append(line)
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def bodies(text: str) -> dict:
    """function name -> its body without comments and blank space (a top-level `}` ends it)."""
    out, current = {}, None
    for line in text.splitlines():
        m = FUNCTION_HEADER.match(line)
        if m:
            current = m.group(2)
            out[current] = ""
        elif current is not None:
            if line.startswith("}"):
                current = None
            else:
                out[current] += "".join(line.split("//")[0].split())
    return out


def untouched(ex: Exercise, text: str) -> list[str]:
    """The functions of the student's file whose body is still the stub's."""
    stubbed = bodies(stub(ex))
    names = ex.todo or {"shade_fragment": ""}
    return [f for f, body in bodies(text).items() if f in names and stubbed.get(f) == body]
