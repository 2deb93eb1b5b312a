"""A render request on the command line: the flags shared by render, check and the other
commands that render, their value parsers (each refuses bad input with one line), and the
Scene they make (`scene_for`).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import replace
from typing import TYPE_CHECKING

from shadelab import numbers
from shadelab.errors import UsageError
from shadelab.meshes.reader import MESH_SUFFIXES
from shadelab.numbers import MAX_POLYGON_OFFSET, MAX_SIZE, MAX_TESSELLATION
from shadelab.scene import (
    DEPTH_BITS,
    INTERPOLATIONS,
    NUMBERS,
    SHADINGS,
    SPECULAR_MODELS,
    VIEWERS,
)

if TYPE_CHECKING:
    from shadelab.scene import Scene

# what a SCENE may be (shadelab.scene.load_scene), in the help of every command that takes one
SCENE_HELP = ("a built-in scene (sphere, shadow, specular), a scene file (path/to/scene.toml), a mesh file "
              f"({' '.join(MESH_SUFFIXES)}) or sample:NAME (shadelab scenes lists them)")

# ------------------------------------------------------------------ value parsers
# (each number's range is the scene's description of it, shadelab.scene.NUMBERS)


def parse_size(text: str) -> tuple:
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m:
        raise UsageError(f"--size takes WxH (for example 512x512), got {text!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if not (numbers.SIZE.holds(w) and numbers.SIZE.holds(h)):
        raise UsageError(f"--size: width and height must be in {numbers.SIZE.range}, got {text}")
    return w, h


def parse_light(text: str) -> tuple:
    v = numbers.Vector(NUMBERS["light_position"], (3, 4)).parse(text, "--light")
    return v if len(v) == 4 else v + (1.0,)


def parse_attenuation(text: str) -> tuple:
    v = numbers.Vector(NUMBERS["attenuation"]).parse(text, "--attenuation")
    if not all(NUMBERS["attenuation"].holds(x) for x in v) or sum(v) <= 0:
        raise UsageError(f"--attenuation: KC, KL, KQ must be >= 0 and not all zero, got {text}")
    return v


def parse_polygon_offset(text: str) -> tuple:
    offset = NUMBERS["polygon_offset"]
    v = numbers.Vector(offset, (2,)).parse(text, "--polygon-offset")
    if not all(offset.holds(x) for x in v):
        raise UsageError(f"--polygon-offset: FACTOR and UNITS must be in {offset.range}, got {text}")
    return v


def parse_depth_bits(text: str) -> int:
    if text not in tuple(map(str, DEPTH_BITS)):
        raise UsageError(f"--depth-bits takes 16 or 24, got {text!r}")
    return int(text)


def parse_tessellation(text: str) -> str | tuple[int, int]:
    if text == "auto":   # chosen from the picture (shadelab.maths.tessellation), once the scene is known
        return "auto"
    m = re.fullmatch(r"(\d+)(?:x(\d+))?", text)
    if not m:
        raise UsageError(f"--tessellation takes N, SxT (slices x stacks) or auto, got {text!r}")
    slices = int(m.group(1))
    stacks = int(m.group(2) or m.group(1))
    if not (NUMBERS["slices"].holds(slices) and NUMBERS["stacks"].holds(stacks)):
        raise UsageError(f"--tessellation: slices in {NUMBERS['slices'].range}, stacks in {NUMBERS['stacks'].range}, "
                         f"got {text}")
    return slices, stacks


def parse_shading(text: str) -> str:
    """--shading: where the lighting is computed (5.3 / 5.4); the highlight's model is another flag."""
    if text in SHADINGS:
        return text
    if text in SPECULAR_MODELS:
        raise UsageError(f"--shading takes {', '.join(SHADINGS)} (where the lighting is computed: per vertex, per "
                         f"fragment, per face); {text} is a highlight, (N.H)^n or (R.V)^n: --specular-model {text}")
    raise UsageError(f"--shading takes {', '.join(SHADINGS)}, got {text!r}")


def parse_sweep(text: str) -> tuple:
    """START:STOP:STEP in degrees -> the angles, STOP excluded."""
    parts = text.split(":")
    if len(parts) != 3:
        raise UsageError(f"--sweep-angle takes START:STOP:STEP in degrees, got {text!r}")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise UsageError(f"--sweep-angle: malformed number in {text!r}") from None
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise UsageError(f"--sweep-angle: numbers must be finite, got {text!r}")
    if step == 0:
        raise UsageError("--sweep-angle: STEP must not be 0")
    count = math.ceil((stop - start) / step - 1e-9)
    if count < 1:
        raise UsageError(f"--sweep-angle {text}: no angle from START towards STOP with this STEP")
    if not numbers.SWEEP_FRAMES.holds(count):
        raise UsageError(f"--sweep-angle {text}: {count} frames, at most {numbers.SWEEP_FRAMES.hi}")
    angles = tuple(start + k * step for k in range(count))
    for a in angles[:2] + angles[-1:]:     # the extremes and the step: GL takes angulo as a float32
        problem = numbers.float32_problem(a)
        if problem:
            raise UsageError(f"--sweep-angle {text}: the angle {a:g} {problem}")
    return angles


def parse_count(text: str) -> int:
    if not re.fullmatch(r"\d+", text) or not numbers.FRAMES.holds(int(text)):
        frames = numbers.FRAMES
        raise UsageError(f"--time takes a whole number of {frames.unit} in {frames.range}, got {text!r}")
    return int(text)


def add_render_flags(r: argparse.ArgumentParser, backend: bool = True) -> None:
    """The flags that describe a render request (shared by render, check and others); each
    one left out keeps the scene file's value."""
    r.add_argument("--size", type=parse_size, metavar="WxH",
                   help=f"image width x height in pixels, each 1..{MAX_SIZE} (default: the scene's, 512x512)")
    r.add_argument("--light", type=parse_light, metavar="X,Y,Z[,W]",
                   help="light0's position in world units (the chapter's x, y, z scrollbars); W = 1 "
                        "positional (default), 0 directional")
    shininess = NUMBERS["shininess"]
    r.add_argument("--shininess", type=shininess.flag("--shininess"), metavar="N",
                   help=f"the Brillo slider: the specular exponent n, {shininess.lo:g}..{shininess.hi:g}")
    r.add_argument("--specular", action=argparse.BooleanOptionalAction, default=None,
                   help="the Especular box: specular material (1,1,1,1) with --shininess, or none")
    r.add_argument("--lighting", action=argparse.BooleanOptionalAction, default=None,
                   help="the chapter's flag l: GL_LIGHTING, the shadow pass and the light's marker")
    r.add_argument("--angle", type=NUMBERS["angle"].flag("--angle"), metavar="DEG",
                   help="angulo: glRotatef(DEG, 1, 1, 0) on the model, in degrees")
    r.add_argument("--axes", action=argparse.BooleanOptionalAction, default=None,
                   help="draw ejes(), the three axes and their arrowheads")
    r.add_argument("--marker", action=argparse.BooleanOptionalAction, default=None,
                   help="draw puntos(), the small sphere at the light's position")
    r.add_argument("--shading", type=parse_shading, metavar="|".join(SHADINGS),
                   help="gouraud (5.3, lit vertices, as fixed-function GL), phong (5.4, lit fragments) or flat")
    r.add_argument("--specular-model", choices=SPECULAR_MODELS,
                   help="blinn: (N.H)^n, as GL; phong: (R.V)^n (5.2)")
    r.add_argument("--viewer", choices=VIEWERS,
                   help="infinite: V = (0,0,1), GL's default; local: V towards the eye")
    r.add_argument("--attenuation", type=parse_attenuation, metavar="KC,KL,KQ",
                   help="the distance factor 1/(kc + kl d + kq d^2) (5.1.3): each >= 0, not all 0")
    r.add_argument("--tessellation", type=parse_tessellation, metavar="N|SxT|auto",
                   help=f"the sphere's slices x stacks (slices {NUMBERS['slices'].lo}..{MAX_TESSELLATION}, "
                        f"stacks {NUMBERS['stacks'].lo}..{MAX_TESSELLATION}); "
                        "auto: as few as the picture needs")
    r.add_argument("--error-budget", type=numbers.PERCENT.flag("--error-budget"), metavar="PCT",
                   help="with --tessellation auto: the share of the image's pixels (percent, 0..100) the "
                        "shading may leave over 2/255 (default 0.5)")
    r.add_argument("--interpolation", choices=INTERPOLATIONS,
                   help="perspective (GL smooth, default) or scanline (the chapter's 5.3 form; numpy backend)")
    add_mesh_flags(r)
    r.add_argument("--depth-bits", type=parse_depth_bits, metavar="16|24",
                   help="depth buffer bits: 16 (GL_DEPTH_COMPONENT16) or 24 (default; GL_DEPTH24_STENCIL8 with "
                        "--shadow-stencil)")
    r.add_argument("--shadow-stencil", action=argparse.BooleanOptionalAction, default=None,
                   help="Kilgard's stencil: the floor writes 3, the shadow draws only on the floor and once per pixel")
    r.add_argument("--shadow-blend", action=argparse.BooleanOptionalAction, default=None,
                   help="blend the shadow pass (GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA): the chapter's alpha 0.9 "
                        "leaves 0.1 of the floor")
    r.add_argument("--polygon-offset", type=parse_polygon_offset, metavar="F,U",
                   help="glPolygonOffset for the shadow pass: F x the depth slope (window z per pixel) + U x the "
                        f"smallest depth step; each in -{MAX_POLYGON_OFFSET:g}..{MAX_POLYGON_OFFSET:g} (-1,-1 pulls "
                        "it forward)")
    r.add_argument("--shadow-clip", action=argparse.BooleanOptionalAction, default=None,
                   help="clip the sphere at the shadow's plane before projecting it (gl_ClipDistance): no false "
                        "shadow from below the floor; gl and numpy only")
    r.add_argument("--platform", choices=["egl", "osmesa"],      # None: resolve_backend_flags
                   help="the headless Mesa context: egl (default) or osmesa")
    if backend:
        from shadelab.backends import BACKENDS
        r.add_argument("--backend", choices=BACKENDS,
                       help="gl (GLSL, default), legacy (fixed-function GL), numpy, analytic (ray-cast truth), "
                            "pyrender")


def resolve_backend_flags(args: argparse.Namespace) -> None:
    """--backend and --platform parse to None when left out, so that a render tells a choice the
    user made (used as named) from the default (gl on EGL, which may give way: shadelab.backends.fallback);
    here the defaults are filled in, and `args.named` is whether either flag was given."""
    if not hasattr(args, "platform"):
        return
    args.named = any(getattr(args, flag, None) is not None for flag in ("backend", "platform"))
    args.platform = args.platform or "egl"
    if hasattr(args, "backend"):
        args.backend = args.backend or "gl"


def add_mesh_flags(r: argparse.ArgumentParser) -> None:
    """The [mesh] table's vertex normals, for a scene that draws a mesh file."""
    from shadelab.meshes import NORMALS
    r.add_argument("--normals", choices=NORMALS,
                   help="a mesh's vertex normals: chapter (5.3: the unweighted average of its polygons' normals), "
                        "angle or area (weighted), face (each polygon's own), file (the file's)")
    n = NUMBERS["mesh_crease"]
    r.add_argument("--crease", type=n.flag("--crease"), metavar="DEG",
                   help=f"a mesh's normals are not averaged across edges sharper than DEG degrees, {n.lo:g}..{n.hi:g}")


def with_mesh_flags(scene: Scene, args: argparse.Namespace) -> Scene:
    from shadelab.scene import with_overrides

    normals, crease = getattr(args, "normals", None), getattr(args, "crease", None)
    if (normals is not None or crease is not None) and not scene.mesh_path:
        raise UsageError("--normals and --crease apply to a mesh; this scene draws the sphere")
    return with_overrides(scene, mesh_normals=normals, mesh_crease=crease)


def scene_for(args: argparse.Namespace, announce: bool = True) -> Scene:
    """The scene named on the command line with the render flags applied; `announce`: print
    what --tessellation auto chose on stdout (a command whose stdout is JSON passes False)."""
    from shadelab.scene import load_scene, with_overrides

    scene = load_scene(args.scene)
    w, h = args.size or (None, None)
    auto = args.tessellation == "auto"
    slices, stacks = (None, None) if auto else (args.tessellation or (None, None))
    scene = with_overrides(
        scene, width=w, height=h, light_position=args.light, shininess=args.shininess,
        specular=args.specular, lighting=args.lighting, angle=args.angle, axes=args.axes,
        marker=args.marker, shading=args.shading, specular_model=args.specular_model,
        viewer=args.viewer, attenuation=args.attenuation, slices=slices, stacks=stacks,
        interpolation=getattr(args, "interpolation", None), depth_bits=getattr(args, "depth_bits", None),
        shadow_stencil=getattr(args, "shadow_stencil", None), shadow_blend=getattr(args, "shadow_blend", None),
        polygon_offset=getattr(args, "polygon_offset", None), shadow_clip=getattr(args, "shadow_clip", None))
    budget = getattr(args, "error_budget", None)
    if budget is not None and not auto:
        raise UsageError("--error-budget applies to --tessellation auto only")
    if auto:   # prints `tessellation SxT (marker SxT, floor NxN)` on stdout
        from shadelab.request import tessellation
        share = tessellation.BUDGET if budget is None else budget / 100.0
        scene = tessellation.apply(scene, quiet=not announce, budget=share)
    scene = with_mesh_flags(scene, args)
    args.flag_warnings = warn_flags(args, scene)      # --strict counts them (cli.cmd_render)
    return scene


# the Scene field each render flag sets, for the flags that can change nothing (stability.flag_findings)
_FLAG_FIELDS = {"light": "light_position", "shininess": "shininess", "specular": "specular",
                "specular_model": "specular_model", "viewer": "viewer", "attenuation": "attenuation",
                "shading": "shading", "marker": "marker", "interpolation": "interpolation",
                "shadow_stencil": "shadow_stencil", "shadow_blend": "shadow_blend",
                "polygon_offset": "polygon_offset", "shadow_clip": "shadow_clip"}


def _depth_bits_unchanged(args: argparse.Namespace, scene: Scene) -> list[str]:
    """--depth-bits decides which surface is in front only where two come within one depth step of
    each other: whether that happens is seen by rendering the request with the scene's own depth."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.request.warnings import refused
    from shadelab.scene import load_scene, with_overrides

    own = load_scene(args.scene).depth_bits
    if own == scene.depth_bits or scene.shadow_stencil or refused(scene, args.backend):
        return []
    backend = get_backend(args.backend, args.platform)
    a = backend.render(build_frame(scene)).to_uint8()
    b = backend.render(build_frame(with_overrides(scene, depth_bits=own))).to_uint8()
    if (a != b).any():
        return []
    return [f"shadelab: warning: flag-depth-unchanged: --depth-bits {scene.depth_bits} changes no pixel of this "
            f"picture: no two surfaces in it come within one {scene.depth_bits}-bit depth step of each other where "
            f"they overlap (it is the scene's {own} bits that the picture shows)"]


def warn_flags(args: argparse.Namespace, scene: Scene) -> list[str]:
    """One `shadelab: warning:` line on stderr per reason a given flag cannot change the picture."""
    from shadelab.request.warnings import flag_findings

    given = {field for dest, field in _FLAG_FIELDS.items() if getattr(args, dest, None) is not None}
    lines = [f.line() for f in flag_findings(scene, given, getattr(args, "backend", None))] if given else []
    if getattr(args, "depth_bits", None) is not None and getattr(args, "backend", None):
        lines += _depth_bits_unchanged(args, scene)
    for line in lines:
        print(line, file=sys.stderr)
    return lines




# ------------------------------------------------------------------ where a setting came from

# the Scene fields a backend may refuse (request.warnings.refused), and the flag that sets each
_REFUSABLE = {"shading": "--shading", "specular_model": "--specular-model", "shadow_clip": "--shadow-clip",
              "shadow_stencil": "--shadow-stencil", "shadow_blend": "--shadow-blend"}
# the backends that draw every Scene (the analytic one refuses the axes and meshes, pyrender is a peer)
_WHOLE_BACKENDS = ("gl", "numpy", "legacy")


def origin(args: argparse.Namespace, scene: Scene, field: str) -> str:
    """Where a Scene field's value came from, as the user wrote it: the flag, the scene file's key
    (shadelab.scene.PATHS) or the default."""
    from shadelab.scene import PATHS, Scene

    value = getattr(scene, field)
    dest = field if field in _FLAG_FIELDS.values() else None
    flag = _REFUSABLE.get(field) or (f"--{dest.replace('_', '-')}" if dest else None)
    if dest is not None and getattr(args, dest, None) is not None:
        return flag if isinstance(value, bool) else f"{flag} {value}"
    table, _, key = PATHS[field].rpartition(".")
    written = "true" if value is True else "false" if value is False else \
        f'"{value}"' if isinstance(value, str) else str(value)
    if value != getattr(Scene(name="x"), field):
        return f"{key} = {written} in [{table}] of {scene.source or args.scene}"
    return f"the default {key} = {written}"


def refusal(args: argparse.Namespace, scene: Scene, backend: str, flag: str) -> UsageError | None:
    """The error for a backend that refuses this request (request.warnings.refused), naming each
    setting it refuses and where that setting came from, and the backends that render it as the
    command takes them (`flag`: check's --backends A,B or render's --backend NAME)."""
    from shadelab.request.warnings import refused
    from shadelab.scene import Scene

    if not refused(scene, backend):
        return None
    default = Scene(name="x")
    changed = [f for f in _REFUSABLE if getattr(scene, f) != getattr(default, f)]
    # a setting is refused when it alone, the others set back to their defaults, is refused
    culprits = [f for f in changed
                if refused(replace(scene, **{g: getattr(default, g) for g in changed if g != f}), backend)]
    able = [b for b in _WHOLE_BACKENDS if not refused(scene, b)]
    fix = f"{flag} {','.join(able)}" if flag == "--backends" else " or ".join(f"{flag} {b}" for b in able)
    settings = ", ".join(origin(args, scene, f) for f in culprits or changed)
    return UsageError(f"the {backend} backend cannot render {settings}" + (f": use {fix}" if able else ""))
