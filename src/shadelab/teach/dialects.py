"""shadelab shaders: the GLSL snippets as a student takes them away.

    shadelab shaders PROGRAM [--stage vertex|fragment] [--dialect 330|es300] [--profile plain|exact]
    shadelab shaders --chunk NAME            one function with what it needs, to paste
    shadelab shaders PROGRAM --uniforms SCENE [render flags]   the values the scene sets (JSON)
    shadelab shaders [PROGRAM] --list        the programs and chunks, or the files of one program
    shadelab shaders PROGRAM --line-map      each spliced line -> chunk file and line

The dialect prelude gives the #version line (glsl/preludes/): 330 is GLSL 3.30 core (desktop GL,
Mesa), es300 is GLSL ES 3.00 (WebGL2: `#version 300 es`, highp floats and ints). A piece that
one dialect lacks gets that dialect's own file in glsl/DIALECT/ under the same path (say
glsl/es300/chunks/x.glsl for a 330-only line); a piece only one dialect needs is named by a
program as DIALECT/PATH and spliced in that dialect alone (GLSL ES compilers also define GL_ES
for a call to it). The profile is "plain" (the chapter's equations, what a student reads) or
"exact" (glsl/exact/ over it: Mesa's fixed-function exactness; the gl backend renders it).

Also here: `validate` (glslangValidator, Khronos' reference front end) and
`profile_difference` (the exact profile against the plain one, rendered by the gl backend).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from typing import TYPE_CHECKING

import numpy as np

from shadelab import shaders
from shadelab.errors import UsageError
from shadelab.output.files import jsonable

if TYPE_CHECKING:
    import argparse

    from shadelab.scene import Scene

GLSLANG_STAGE = {"vertex": "vert", "fragment": "frag"}


# ------------------------------------------------------------------ glslangValidator

def validate(shader: shaders.Shader, stage: str) -> tuple[bool, str]:
    """(compiles, log with chunk files and lines) by glslangValidator, reading the text on stdin."""
    exe = shutil.which("glslangValidator")
    if not exe:
        raise UsageError("glslangValidator is missing: apt-get install glslang-tools")
    r = subprocess.run([exe, "--stdin", "-S", GLSLANG_STAGE[stage]], input=shader.text,
                       capture_output=True, text=True)
    log = "\n".join(x for x in (r.stdout + r.stderr).splitlines() if x.strip() and x.strip() != "stdin")
    return r.returncode == 0, shaders.map_log(log, shader)


# ------------------------------------------------------------------ uniforms of a scene

_UNIFORM = re.compile(r"^\s*uniform\s+\w+\s+(\w+)\s*;", re.M)


def declared_uniforms(program: str, profile: str) -> set[str]:
    return {m.group(1) for sh in shaders.program_shaders(program, "330", profile) for m in _UNIFORM.finditer(sh.text)}


def dumps(obj: object, indent: int = 0) -> str:
    """JSON with each list of numbers (a vector, a matrix row) on one line."""
    pad = "  " * indent
    if isinstance(obj, dict):
        items = [f'{pad}  {json.dumps(k)}: {dumps(v, indent + 1).lstrip()}' for k, v in obj.items()]
        return pad + "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list) and obj and all(isinstance(x, (int, float)) for x in obj):
        return pad + json.dumps(obj)
    if isinstance(obj, list):
        return pad + "[\n" + ",\n".join(dumps(x, indent + 1) for x in obj) + "\n" + pad + "]"
    return pad + json.dumps(obj)


def scene_uniforms(scene: Scene, program: str, profile: str = "plain") -> dict:
    """The uniforms the gl backend sets for each draw of `scene` that uses `program` (those the
    program declares)."""
    from shadelab.backends.gl import uniform_values
    from shadelab.frame import build_frame

    frame = build_frame(scene)
    declared = declared_uniforms(program, profile)
    draws = [d for d in frame.draws if d.program == program]
    if not draws:
        used = sorted({d.program for d in frame.draws})
        raise UsageError(f"no draw of {scene.name} uses the {program} program (its draws use {', '.join(used)}; "
                         "--shading, --no-lighting choose)")
    return {
        "program": program, "profile": profile, "scene": scene.name, "size": [scene.width, scene.height],
        "matrices": "rows: m[row][col]; GLSL's mat4(...) and glUniformMatrix4fv take columns",
        "draws": [{"name": d.name, "uniforms": {k: jsonable(v) for k, v in uniform_values(frame, d, profile).items()
                                                 if k.split(".")[0] in declared}}
                  for d in draws],
    }


# ------------------------------------------------------------------ the two profiles

def profile_difference(scene: Scene, platform: str = "egl", witness: bool = False) -> dict:
    """The gl backend's exact profile against the plain one for one request: pixels that
    differ, the largest difference in 1/255 steps, and the share within 1/255; with witness,
    each profile against real fixed-function GL (the legacy backend) too."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.qa.check import agreement

    frame = build_frame(scene)
    exact = get_backend("gl", platform).render(frame).to_uint8()[..., :3]
    plain = _plain_backend(platform).render(frame).to_uint8()[..., :3]
    a = agreement(exact, plain)
    differ = int(np.count_nonzero(np.any(exact != plain, axis=-1)))
    out = {"pixels": a["pixels"], "differ": differ, "max_steps": a["max_diff"], "within1": a["within1"]}
    if witness and scene.shading != "phong" and scene.specular_model == "blinn":
        fixed = get_backend("legacy", platform).render(frame).to_uint8()[..., :3]
        for name, img in (("exact", exact), ("plain", plain)):
            w = agreement(img, fixed)
            out[f"{name}_vs_legacy"] = {"within1": w["within1"], "max_steps": w["max_diff"]}
    return out


_plain: dict = {}


def _plain_backend(platform: str):
    from shadelab.backends.gl import GLBackend

    if platform not in _plain:
        _plain[platform] = GLBackend(platform, profile="plain")
    return _plain[platform]


# Requests on which the two profiles are measured (README "The two profiles"): the chapter's scenes,
# and the cases where Mesa's exactness matters: a directional light (object-space lighting,
# CPU-normalised L and H), an attenuated light (the distance factor as Mesa builds it) and
# shininess 0 with an attenuated light (the quirk).
PROFILE_CASES = (
    ("as shipped", {}),
    ("directional light 1,2,3,0", {"light_position": (1.0, 2.0, 3.0, 0.0)}),
    ("attenuation 1,0.1,0.05", {"attenuation": (1.0, 0.1, 0.05)}),
    ("attenuation 1,0.1,0.05, shininess 0", {"attenuation": (1.0, 0.1, 0.05), "specular": True, "shininess": 0.0}),
)


def profile_table(size: tuple[int, int] = (512, 512), out=None) -> list[dict]:
    """Each chapter scene, shading and case of PROFILE_CASES: exact against plain, and for the
    per-vertex shadings each profile against real fixed-function GL (legacy)."""
    from shadelab.scene import load_scene, with_overrides

    out = out or sys.stdout
    rows = []
    for name in ("sphere", "shadow", "specular"):
        for shading in ("gouraud", "phong", "flat"):
            for case, overrides in PROFILE_CASES:
                scene = with_overrides(load_scene(name), width=size[0], height=size[1], shading=shading, **overrides)
                r = profile_difference(scene, witness=True)
                rows.append({"scene": name, "shading": shading, "case": case, **r})
                legacy = "".join(f"  {k}: max {r[f'{k}_vs_legacy']['max_steps']:3d}/255" for k in ("exact", "plain")
                                 if f"{k}_vs_legacy" in r)
                print(f"{name:9s} {shading:8s} {case:38s} {r['differ']:7d} px differ  max {r['max_steps']:3d}/255  "
                      f"within 1/255 {r['within1']:.4%}{legacy}", file=out)
    return rows


# ------------------------------------------------------------------------ the command

def add_parser(sub: argparse._SubParsersAction) -> None:
    from shadelab.request.flags import add_render_flags

    s = sub.add_parser("shaders", help="print a GLSL program stage, a chunk, or the uniforms a scene sets")
    s.add_argument("program", nargs="?", choices=sorted(shaders.PROGRAMS), metavar="PROGRAM",
                   help=f"one of {', '.join(shaders.PROGRAMS)}")
    s.add_argument("--stage", choices=shaders.STAGES, help="print one stage, ready to compile (default: both)")
    s.add_argument("--dialect", choices=shaders.DIALECTS, default="330",
                   help="330: GLSL 3.30 core (default); es300: GLSL ES 3.00, WebGL2")
    s.add_argument("--profile", choices=shaders.PROFILES, default="plain",
                   help="plain: the chapter's equations (default); exact: Mesa's fixed-function exactness "
                        "(glsl/exact/), what the gl backend renders")
    s.add_argument("--chunk", metavar="NAME", help="print one chunk (e.g. lambert) with the chunks it needs")
    s.add_argument("--uniforms", metavar="SCENE",
                   help="print, as JSON, the uniforms SCENE (with the render flags) sets for PROGRAM's draws")
    s.add_argument("--list", action="store_true", help="list programs and chunks, or the files of PROGRAM")
    s.add_argument("--line-map", action="store_true", help="show each spliced line's chunk file and line")
    add_render_flags(s, backend=False)
    s.set_defaults(run=run)


def _first_comment(text: str) -> str:
    for line in text.splitlines():
        if line.startswith("//"):
            return line[2:].strip()
    return ""


def _print_line_map(shader: shaders.Shader, out) -> None:
    width = max(len(f"{f}:{k}") for f, k in shader.origins)
    for i, ((f, k), line) in enumerate(zip(shader.origins, shader.text.splitlines()), 1):
        print(f"{i:4d}  {f + ':' + str(k):{width}s}  {line}", file=out)


def run(args: argparse.Namespace) -> int:
    out = sys.stdout
    if args.chunk:
        c = shaders.chunk(args.chunk, args.dialect, args.profile)
        _print_line_map(c, out) if args.line_map else out.write(c.text)
        return 0
    if args.list and not args.program:
        root = shaders.glsl_dir()
        print("programs (vertex + fragment):", file=out)
        for name, (vert, frag) in shaders.PROGRAMS.items():
            print(f"  {name:8s} {vert} + {frag}", file=out)
        print("chunks (glsl/chunks/, what a student reads):", file=out)
        for name in shaders.chunk_names():
            print(f"  {name:16s} {_first_comment((root / 'chunks' / f'{name}.glsl').read_text())}", file=out)
        print("exact profile (glsl/exact/, what the gl backend renders):", file=out)
        for p in sorted((root / shaders.EXACT_DIR).rglob("*.glsl")):
            rel = p.relative_to(root / shaders.EXACT_DIR).as_posix()
            what = f"replaces {rel}" if (root / rel).is_file() else "adds to the chunks"
            print(f"  {p.relative_to(root).as_posix():36s} {what}", file=out)
        print(f"dialects: {', '.join(shaders.DIALECTS)} (glsl/preludes/)", file=out)
        return 0
    if not args.program:
        raise UsageError("shaders: name a PROGRAM (or --chunk NAME, or --list)")
    if args.uniforms:
        from shadelab.request.flags import scene_for

        args.scene = args.uniforms
        if args.shading is None and args.program in ("gouraud", "phong", "flat"):
            args.shading = args.program         # the program's own shading, unless asked otherwise
        print(dumps(scene_uniforms(scene_for(args, announce=False), args.program, args.profile)), file=out)
        return 0
    stages = dict(zip(shaders.STAGES, shaders.program_shaders(args.program, args.dialect, args.profile)))
    chosen = [args.stage] if args.stage else list(shaders.STAGES)
    for stage in chosen:
        shader = stages[stage]
        if args.list:
            print(f"{args.program} {stage} stage ({args.dialect}, {args.profile}): " + " ".join(shader.files), file=out)
            continue
        if args.line_map:
            print(f"// ---- {args.program}: {stage} shader ({args.dialect}, {args.profile})", file=out)
            _print_line_map(shader, out)
            continue
        if not args.stage:
            print(f"// ---- {args.program}: {stage} shader", file=out)
        out.write(shader.text)
    return 0
