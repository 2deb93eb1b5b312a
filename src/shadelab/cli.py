"""The command line: shadelab render | shaders | scenes.

Bad input ends with one line on stderr and exit status 2 (UsageError), never a traceback
and never an output file.
"""

from __future__ import annotations

import argparse
import math
import re
import statistics
import sys
import time

from shadelab.errors import UsageError
from shadelab.scene import INTERPOLATIONS, MAX_SIZE, MAX_TESSELLATION, SHADINGS, SPECULAR_MODELS, VIEWERS

PROG = "shadelab"


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own prints the usage first)
        raise UsageError(message)


# ------------------------------------------------------------------ value parsers

def _floats(text: str, what: str, counts: tuple) -> tuple:
    parts = text.split(",")
    if len(parts) not in counts:
        raise UsageError(f"{what} takes {' or '.join(map(str, counts))} comma-separated numbers, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise UsageError(f"{what}: malformed number in {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f"{what}: numbers must be finite, got {text!r}")
    return values


def parse_size(text: str) -> tuple:
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m:
        raise UsageError(f"--size takes WxH (for example 512x512), got {text!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
        raise UsageError(f"--size: width and height must be in [1, {MAX_SIZE}], got {text}")
    return w, h


def parse_light(text: str) -> tuple:
    v = _floats(text, "--light", (3, 4))
    return v if len(v) == 4 else v + (1.0,)


def parse_attenuation(text: str) -> tuple:
    v = _floats(text, "--attenuation", (3,))
    if min(v) < 0 or sum(v) <= 0:
        raise UsageError(f"--attenuation: KC, KL, KQ must be >= 0 and not all zero, got {text}")
    return v


def parse_tessellation(text: str):
    if text == "auto":   # chosen from the picture (shadelab.tessellation), once the scene is known
        return "auto"
    m = re.fullmatch(r"(\d+)(?:x(\d+))?", text)
    if not m:
        raise UsageError(f"--tessellation takes N, SxT (slices x stacks) or auto, got {text!r}")
    slices = int(m.group(1))
    stacks = int(m.group(2) or m.group(1))
    if not (3 <= slices <= MAX_TESSELLATION and 2 <= stacks <= MAX_TESSELLATION):
        raise UsageError(f"--tessellation: slices in [3, {MAX_TESSELLATION}], stacks in [2, {MAX_TESSELLATION}], got {text}")
    return slices, stacks


def parse_number(flag: str, lo: float = -math.inf, hi: float = math.inf):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise UsageError(f"{flag}: malformed number {text!r}") from None
        if not math.isfinite(v):
            raise UsageError(f"{flag}: must be finite, got {text}")
        if not lo <= v <= hi:
            raise UsageError(f"{flag}: must be in [{lo:g}, {hi:g}], got {text}")
        return v
    return parse


def parse_sweep(text: str) -> tuple:
    from shadelab.animate import parse_sweep as parse   # START:STOP:STEP -> the angles
    return parse(text)


def parse_count(text: str) -> int:
    if not re.fullmatch(r"\d+", text) or not 1 <= int(text) <= 100000:
        raise UsageError(f"--time takes a whole number of frames in [1, 100000], got {text!r}")
    return int(text)


# ------------------------------------------------------------------ commands

def build_parser() -> Parser:
    p = Parser(prog=PROG, description="The basic lighting model, rendered headlessly.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    r = sub.add_parser("render", help="render a chapter scene or a scene file")
    r.add_argument("scene", help="sphere, shadow, specular, or path/to/scene.toml")
    r.add_argument("-o", "--output", help="output image (.png, .tif, .exr); default SCENE.png")
    add_render_flags(r)
    r.add_argument("--sweep-angle", type=parse_sweep, metavar="START:STOP:STEP",
                   help="render angulo = START, START+STEP, ... (STOP excluded) to -o frames/%%03d.png, out.gif or out.mp4")
    r.add_argument("--time", type=parse_count, metavar="N",
                   help="render N more frames after the first and print the median ms/frame on stderr")

    s = sub.add_parser("shaders", help="print a GLSL program with its chunks spliced in")
    s.add_argument("program", choices=["gouraud", "phong", "flat", "unlit", "shadow"])

    sub.add_parser("scenes", help="list the built-in scenes")
    for module in COMMAND_MODULES:
        _command_module(module).add_parser(sub)
    return p


def add_render_flags(r: argparse.ArgumentParser, backend: bool = True) -> None:
    """The flags that describe a render request (shared by render, check and others)."""
    r.add_argument("--size", type=parse_size, metavar="WxH")
    r.add_argument("--light", type=parse_light, metavar="X,Y,Z[,W]")
    r.add_argument("--shininess", type=parse_number("--shininess", 0, 128), metavar="N")
    r.add_argument("--specular", action=argparse.BooleanOptionalAction, default=None)
    r.add_argument("--lighting", action=argparse.BooleanOptionalAction, default=None)
    r.add_argument("--angle", type=parse_number("--angle"), metavar="DEG")
    r.add_argument("--axes", action=argparse.BooleanOptionalAction, default=None)
    r.add_argument("--marker", action=argparse.BooleanOptionalAction, default=None)
    r.add_argument("--shading", choices=SHADINGS)
    r.add_argument("--specular-model", choices=SPECULAR_MODELS)
    r.add_argument("--viewer", choices=VIEWERS)
    r.add_argument("--attenuation", type=parse_attenuation, metavar="KC,KL,KQ")
    r.add_argument("--tessellation", type=parse_tessellation, metavar="N|SxT|auto")
    r.add_argument("--interpolation", choices=INTERPOLATIONS,
                   help="perspective (GL smooth, default) or scanline (the chapter's 5.3 form; numpy backend)")
    r.add_argument("--platform", choices=["egl", "osmesa"], default="egl")
    if backend:
        from shadelab.backends import BACKENDS
        r.add_argument("--backend", choices=BACKENDS, default="gl")


def scene_for(args):
    """The scene named on the command line with the render flags applied."""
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
        interpolation=getattr(args, "interpolation", None))
    if auto:   # prints `tessellation SxT` on stderr
        from shadelab import tessellation
        scene = tessellation.apply(scene)
    return scene


def cmd_render(args) -> int:
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.imageio import AtomicOutput

    scene = scene_for(args)
    if args.sweep_angle:   # the chapter's rotating angulo, one frame per angle (shadelab.animate)
        from shadelab.animate import run_sweep
        return run_sweep(args, scene)
    out = AtomicOutput(args.output or f"{scene.name}.png")   # fails now if unwritable
    try:
        frame = build_frame(scene)
        backend = get_backend(args.backend, args.platform)
        float_target = out.kind == "float"
        image = backend.render(frame, float_target=float_target)
        if args.time:
            times = []
            for _ in range(args.time):
                t0 = time.perf_counter()
                backend.render(frame, float_target=float_target)
                times.append((time.perf_counter() - t0) * 1000.0)
        out.commit(image.rgba if float_target else image.to_uint8())
    except BaseException:
        out.abort()
        raise
    if args.time:
        print(f"median {statistics.median(times):.2f} ms/frame", file=sys.stderr)
    return 0


def cmd_shaders(args) -> int:
    from shadelab import shaders

    vert, frag = shaders.program_sources(args.program)
    print(f"// ---- {args.program}: vertex shader\n{vert}\n// ---- {args.program}: fragment shader\n{frag}", end="")
    return 0


def cmd_scenes(args) -> int:
    from shadelab.scene import BUILTIN, load_scene

    for name in BUILTIN:
        print(f"{name:10s} {load_scene(name).source}")
    return 0


# Further commands live in their own modules: each has add_parser(subparsers), which names
# the command, and run(args) -> exit status. A module that is not there yet is skipped.
COMMAND_MODULES = [
    "shadelab.check",      # shadelab check: two backends, one request, agreement figures
    "shadelab.compare",    # shadelab compare: two image files, OIIO metrics and FLIP
    "shadelab.bench",      # shadelab bench / chart: speed against accuracy
]


def _command_module(name):
    import importlib
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as e:
        if e.name != name:
            raise
        return _Missing


class _Missing:
    @staticmethod
    def add_parser(sub):
        pass


# options whose value may start with "-" (argparse would take "-3,2,4" for an option)
NUMERIC_OPTIONS = {"--light", "--attenuation", "--angle", "--shininess", "--sweep-angle"}


def _join_numeric_values(argv: list) -> list:
    out, i = [], 0
    while i < len(argv):
        if argv[i] in NUMERIC_OPTIONS and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv=None) -> int:
    try:
        argv = _join_numeric_values(list(sys.argv[1:] if argv is None else argv))
        args = build_parser().parse_args(argv)
        builtin = {"render": cmd_render, "shaders": cmd_shaders, "scenes": cmd_scenes}
        if args.command in builtin:
            return builtin[args.command](args)
        return args.run(args)   # commands from COMMAND_MODULES set run with set_defaults(run=...)
    except UsageError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
