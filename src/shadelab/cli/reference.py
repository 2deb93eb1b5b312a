"""The scene file reference of docs/user-guide.md, written from the scene schema.

`reference()` is the text between the guide's `<!-- scene-keys -->` markers (not a
`<!-- shadelab: -->` directive: the guide is checked in as its readers see it): every
table and key of shadelab.scene.SCHEMA with its type, its default (the Scene field's), its
range (shadelab.numbers) or choices, what it does and the chapter's call it stands for.
tests/test_scene_reference.py fails when the page and this text differ;
`python -m shadelab.cli.reference --write` rewrites the section.
"""

from __future__ import annotations

import math
import sys
import textwrap
from dataclasses import MISSING, fields
from pathlib import Path

from shadelab.meshes.reader import MESH_NORMALS
from shadelab.numbers import MAX_COORDINATE
from shadelab.scene import DEPTH_BITS, INTERPOLATIONS, NUMBERS, SCHEMA, SHADINGS, SPECULAR_MODELS, VIEWERS, Scene

BEGIN = "<!-- scene-keys: written by python -m shadelab.cli.reference --write -->"
END = "<!-- /scene-keys -->"
GUIDE = Path(__file__).resolve().parents[3] / "docs" / "user-guide.md"

# a Scene field that takes one of a few words or numbers
CHOICES = {"viewer": VIEWERS, "mesh_normals": MESH_NORMALS, "shading": SHADINGS,
           "specular_model": SPECULAR_MODELS, "interpolation": INTERPOLATIONS, "depth_bits": DEPTH_BITS}

# what each table is, in the chapter's words
TABLES = {
    "": "the file's top level",
    "output": "the framebuffer",
    "camera": "the view: gluPerspective(fovy, W/H, near, far) after gluLookAt(eye, center, up)",
    "light0": "GL_LIGHT0, set in iluminacion() after the view transform (glLightfv)",
    "light_model": "glLightModelfv / glLightModeli",
    "material": "the material beside glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE)",
    "sphere": "the lit sphere, gluSphere(Sphere, radius, slices, stacks); replaced by [mesh]",
    "mesh": "a mesh file drawn where the sphere was (see Meshes); `path` is required",
    "marker": "puntos(): the small sphere drawn at the light's position",
    "axes": "ejes(): the grey axes from +5 to -5",
    "floor": "the floor quad; the table's presence draws it (absent: no floor)",
    "shadow": "the planar shadow, myShadowMatrix(floor_equation, lightPos); the table's presence draws it "
              "and needs [floor]",
    "toggles": "the chapter's switches and the renderer's choices (each also a render flag)",
}

# table.key -> (what it does, the chapter's call or GL state it stands for)
KEYS = {
    "name": ("the scene's name: the picture is NAME.png without -o", "-"),
    "description": ("free text, shown nowhere but the file", "-"),
    "output.size": ("width and height in pixels", "glViewport(0, 0, W, H)"),
    "output.clear_color": ("background RGBA", "glClearColor"),
    "output.depth_bits": ("depth buffer precision (24 with a stencil: GL_DEPTH24_STENCIL8)",
                          "GL_DEPTH_COMPONENT16 / 24"),
    "camera.eye": ("where the camera stands", "gluLookAt eye"),
    "camera.center": ("the point it looks at", "gluLookAt center"),
    "camera.up": ("which way is up", "gluLookAt up"),
    "camera.fovy": ("vertical field of view, degrees", "gluPerspective fovy"),
    "camera.near": ("near clip distance (< far)", "gluPerspective zNear"),
    "camera.far": ("far clip distance", "gluPerspective zFar"),
    "light0.position": ("x, y, z, w in world space; w = 0 directional, 1 positional", "GL_POSITION"),
    "light0.ambient": ("the light's ambient RGBA", "GL_AMBIENT"),
    "light0.diffuse": ("the light's diffuse RGBA", "GL_DIFFUSE"),
    "light0.specular": ("the light's specular RGBA", "GL_SPECULAR"),
    "light0.attenuation": ("kc, kl, kq of the distance factor d = kc + kl dist + kq dist^2 (5.1.3), not all 0",
                           "GL_CONSTANT / LINEAR / QUADRATIC_ATTENUATION"),
    "light_model.ambient": ("global ambient RGBA", "GL_LIGHT_MODEL_AMBIENT"),
    "light_model.viewer": ("the view vector: fixed (0, 0, 1) or toward the eye", "GL_LIGHT_MODEL_LOCAL_VIEWER"),
    "material.specular": ("specular RGBA when [toggles] specular is on (off: 0, 0, 0, 1)", "GL_SPECULAR"),
    "material.shininess": ("the exponent n of the highlight (off: 0)", "GL_SHININESS"),
    "sphere.radius": ("radius", "gluSphere radius"),
    "sphere.color": ("RGB: ambient and diffuse through colour material", "glColor3f"),
    "sphere.slices": ("slices around the axis (--tessellation)", "gluSphere slices"),
    "sphere.stacks": ("stacks from pole to pole", "gluSphere stacks"),
    "mesh.path": ("OBJ, PLY, STL, OFF, GLB/glTF in this file's folder or below, or sample:NAME", "-"),
    "mesh.normals": ("the vertex-normal rule (5.3)", "glNormal3fv per vertex"),
    "mesh.crease": ("degrees: no averaging across sharper edges (none: average all)", "-"),
    "mesh.color": ("RGB, as the sphere's", "glColor3f"),
    "mesh.scale": ("one number or [sx, sy, sz], each > 0", "glScalef"),
    "mesh.translate": ("offset", "glTranslatef"),
    "mesh.fit": ("centre and scale into the unit sphere first", "-"),
    "marker.radius": ("radius", "gluSphere(0.1, 50, 50)"),
    "marker.color": ("RGB", "glColor3f(1, 1, 1)"),
    "marker.slices": ("slices", "gluSphere slices"),
    "marker.stacks": ("stacks", "gluSphere stacks"),
    "axes.color": ("RGB of the lines and arrowheads", "glColor3f in ejes()"),
    "floor.height": ("the floor's y", "HEIGHTFLOOR"),
    "floor.size": ("half the side: the quad spans -size..size in x and z", "SIZEFLOOR"),
    "floor.subdivisions": ("n x n quads (the listing's one quad: 1)", "glBegin(GL_QUADS)"),
    "floor.color": ("RGB", "glColor3f(0, 0, 1)"),
    "shadow.lift": ("the shadow's plane above the floor", "floor_equation (0, 1, 0, -(HEIGHTFLOOR + lift))"),
    "shadow.color": ("RGBA (the alpha acts only with shadow_blend)", "glColor4f(0, 0, 0, 0.9)"),
    "toggles.lighting": ("light the scene; off also skips the shadow pass", "the flag l: glEnable(GL_LIGHTING)"),
    "toggles.specular": ("the Especular box: material.specular and shininess on, or none", "specref1 / specref2"),
    "toggles.axes": ("draw the axes", "ejes()"),
    "toggles.marker": ("draw the light's marker", "puntos()"),
    "toggles.angle": ("degrees the sphere turns about (1, 1, 0)", "glRotatef(angulo, 1, 1, 0)"),
    "toggles.shading": ("per vertex (5.3), per fragment (5.4) or per polygon", "glShadeModel"),
    "toggles.specular_model": ("the highlight: (N.H)^n or (R.V)^n (5.1.4)", "-"),
    "toggles.interpolation": ("perspective-correct, or 5.3's screen-linear scanline (numpy backend only)",
                              "GL smooth"),
    "toggles.shadow_stencil": ("the shadow only on the floor, once per pixel", "glStencilFunc / glStencilOp"),
    "toggles.shadow_blend": ("blend the shadow with its alpha", "glBlendFunc(GL_SRC_ALPHA, ...)"),
    "toggles.polygon_offset": ("factor, units for the shadow pass; (0, 0) is off", "glPolygonOffset"),
    "toggles.shadow_clip": ("clip the caster at the shadow's plane (gl and numpy)", "gl_ClipDistance"),
}

_DEFAULTS = {f.name: f.default for f in fields(Scene) if f.default is not MISSING}


def _value(v) -> str:
    """A default as written in TOML."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def _range(target: str) -> str:
    """A number's range as the checks hold it (a coordinate: at most MAX_COORDINATE in magnitude)."""
    number, top = NUMBERS[target], f"{MAX_COORDINATE:g}".replace("e+", "e")
    if number.coordinate and number.lo == -math.inf:
        return f"\\|x\\| <= {top}"
    if number.coordinate:
        return f"{number.range[:-4]}{top}]"
    return number.range.replace("inf]", "inf)")        # finite: infinity is refused


def _row(table: str, key: str, target) -> list[str]:
    """type, default, range of one key."""
    path = f"{table}.{key}" if table else key
    if target is None:
        return ["string", "none", "-"]
    if target == "name":
        return ["string", "the file's name", "a plain name (see Scenes)"]
    if isinstance(target, tuple):            # output.size: the Scene's width and height
        return ["[int, int]", _value(tuple(_DEFAULTS[t] for t in target)), f"each {_range(target[0])}"]
    default = _DEFAULTS[target]
    if target in CHOICES:
        kind = "string" if isinstance(default, str) else "int"
        return [kind, _value(default), " \\| ".join(map(str, CHOICES[target]))]
    if target == "mesh_path":
        return ["string", "required", "a file or sample:NAME"]
    if target == "mesh_crease":
        return ["number", "none", _range(target)]
    if target == "mesh_scale":
        return ["number or [3 numbers]", "1.0", f"each {_range(target)}"]
    if isinstance(default, bool):
        return ["bool", _value(default), "true \\| false"]
    if target in NUMBERS:
        kind = "int" if NUMBERS[target].whole else "number"
        if isinstance(default, tuple):
            return [f"[{len(default)} numbers]", _value(default), f"each {_range(target)}"]
        return [kind, _value(default), _range(target)]
    raise KeyError(f"{path}: no type known to the reference")


def reference() -> str:
    """The section between BEGIN and END, markers excluded: a table per scene table."""
    missing = [p for t, keys in SCHEMA.items() for k in keys if (p := f"{t}.{k}" if t else k) not in KEYS]
    extra = [p for p in KEYS if p.split(".")[-1] not in SCHEMA.get(p.split(".")[0] if "." in p else "", {})]
    if missing or extra:
        raise KeyError(f"the reference and the schema differ: undescribed {missing}, unknown {extra}")
    d = _DEFAULTS
    intro = ("A key left out takes the default below (OpenGL's own where GL has one), so a file with one "
             f"table is a whole scene: the camera stands at eye {_value(d['eye'])} looking at "
             f"{_value(d['center'])}, up {_value(d['up'])}, fovy {d['fovy']!r}, near {d['near']!r}, far "
             f"{d['far']!r}; a {d['width']}x{d['height']} picture of a radius {d['sphere_radius']!r} red sphere "
             f"lit by light0 at {_value(d['light_position'])}, with the marker and the axes, no floor and no "
             "shadow. Ranges: [a, b] holds its ends, (a, b) does not.")
    out = [textwrap.fill(intro, 100, break_on_hyphens=False), ""]
    for table, keys in SCHEMA.items():
        out.append(f"**{'[' + table + ']' if table else 'top level'}**: {TABLES[table]}.")
        out.append("")
        out.append("| key | type | default | range | what it does | stands for |")
        out.append("|---|---|---|---|---|---|")
        for key, (target, _) in keys.items():
            what, call = KEYS[f"{table}.{key}" if table else key]
            out.append("| " + " | ".join([f"`{key}`", *_row(table, key, target), what, call]) + " |")
        out.append("")
    return "\n".join(out) + "\n"


def section(text: str) -> str:
    """The guide's text between the markers."""
    start, end = text.index(BEGIN) + len(BEGIN) + 1, text.index(END)
    return text[start:end]


def write(path: Path = GUIDE) -> None:
    """Rewrite the guide's section from the schema."""
    text = path.read_text()
    start, end = text.index(BEGIN) + len(BEGIN) + 1, text.index(END)
    path.write_text(text[:start] + reference() + text[end:])


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        write()
    else:
        sys.stdout.write(reference())
