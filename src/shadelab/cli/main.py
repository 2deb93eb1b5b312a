"""The command line: shadelab render | scenes, and the commands of COMMAND_MODULES.

Bad input ends with one line on stderr and exit status 2 (UsageError), never a traceback
and never an output file.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import statistics
import sys
import textwrap
import threading
import time
import traceback
from typing import TYPE_CHECKING

from shadelab import __version__, interrupts
from shadelab.errors import Terminated, UsageError
from shadelab.request.flags import (
    SCENE_HELP,
    add_render_flags,
    parse_count,
    parse_sweep,
    refusal,
    resolve_backend_flags,
    scene_for,
)

if TYPE_CHECKING:
    from shadelab.scene import Scene

PROG = "shadelab"


class Formatter(argparse.HelpFormatter):
    """argparse's help, wrapped without breaking a flag's name at its hyphens."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return textwrap.fill(" ".join(text.split()), width, initial_indent=indent, subsequent_indent=indent,
                             break_on_hyphens=False)


class Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # one line, exit 2 (argparse's own prints the usage first)
        raise UsageError(message)


# ------------------------------------------------------------------ commands

def build_parser(command: str | None = None) -> Parser:
    """The whole command line; with `command` (a word of COMMANDS, or render / scenes) only the
    module that command lives in is imported, so that `shadelab render` does not load every
    command's module (bench's, the atlas', the teaching tools') before it starts."""
    p = Parser(prog=PROG, description="The basic lighting model, rendered headlessly.")
    p.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    r = sub.add_parser("render", help="render a chapter scene or a scene file")
    r.add_argument("scene", help=SCENE_HELP)
    r.add_argument("-o", "--output",
                   help="output image (.png, .tif, .exr); default NAME.png in the current folder, NAME the "
                        "scene's name (none with --time)")
    add_render_flags(r)
    r.add_argument("--sweep-angle", type=parse_sweep, metavar="START:STOP:STEP",
                   help="render angulo = START, START+STEP, ... degrees (STOP excluded) to -o frames/%%03d.png, "
                        "out.gif or out.mp4")
    r.add_argument("--time", type=parse_count, metavar="N",
                   help="render N more frames after the first and print the median ms/frame on stdout; "
                        "writes no picture unless -o is given")
    r.add_argument("--strict", action="store_true",
                   help="exit 3 (the image still written) when the request falls into a known failure mode "
                        "(the `shadelab: warning:` lines; shadelab atlas measures them)")

    sub.add_parser("scenes", help="list the built-in scenes")
    if command in ("render", "scenes"):
        modules = []
    elif command in COMMANDS:
        modules = [COMMANDS[command]]
    else:                              # no command, --help, or a mistyped one: every choice listed
        modules = COMMAND_MODULES
    for module in modules:
        importlib.import_module(module).add_parser(sub)
    return p


def cmd_render(args: argparse.Namespace) -> int:
    from shadelab.backends.fallback import open_backend
    from shadelab.frame import build_frame
    from shadelab.output.files import AtomicOutput, refuse_directory

    scene = scene_for(args)                  # prints the flags' warnings
    refused = refusal(args, scene, args.backend, "--backend") if args.named else None
    if refused is not None:                  # the setting refused, where it came from, the fix
        raise refused
    warned = warn(scene) or bool(args.flag_warnings)   # before the render starts: a long one shows them at once
    if args.sweep_angle:   # the chapter's rotating angulo, one frame per angle (shadelab.output.animate)
        from shadelab.output.animate import run_sweep
        status, fell_back = run_sweep(args, scene)
        return 3 if status == 0 and (warned or fell_back) and args.strict else status
    # the default: NAME.png in the current folder (scene.name is a plain name: shadelab.names.plain_name);
    # a render for timing only (--time without -o) writes nothing
    if args.output:        # before its extension is judged: -o outdir as -o dir.png
        refuse_directory(args.output, f"give a file, such as {os.path.join(args.output, scene.name + '.png')}")
    out = None if args.time and not args.output else AtomicOutput(args.output or f"{scene.name}.png")
    try:
        frame = build_frame(scene)
        backend, fell_back = open_backend(args)   # gl on EGL, or the next road with a warning line
        float_target = out is not None and out.kind == "float"
        image = backend.render(frame, float_target=float_target)
        if args.time:
            times = []
            for _ in range(args.time):
                t0 = time.perf_counter()
                backend.render(frame, float_target=float_target)
                times.append((time.perf_counter() - t0) * 1000.0)
        if out is not None:
            out.commit(image.rgba if float_target else image.to_uint8())
    except BaseException:
        if out is not None:
            out.abort()
        raise
    if out is not None and not args.output:  # where the picture went, when shadelab chose
        print(f"wrote {out.path}")
    if args.time:
        print(f"median {statistics.median(times):.2f} ms/frame")
    return 3 if (warned or fell_back) and args.strict else 0


def warn(scene: Scene) -> bool:
    """Print one `shadelab: warning:` line per known failure mode the request falls into."""
    from shadelab.request.warnings import findings

    lines = [f.line() for f in findings(scene)]
    for line in lines:
        print(line, file=sys.stderr)
    return bool(lines)


def cmd_scenes(args: argparse.Namespace) -> int:
    from shadelab.scene import BUILTIN, load_scene

    for name in BUILTIN:
        print(f"{name:10s} {load_scene(name).source}")
    from shadelab.meshes import SAMPLES, sample_dir
    for name in SAMPLES:    # mesh files: shadelab render sample:NAME, or [mesh] path = "sample:NAME"
        print(f"sample:{name:10s} {sample_dir() / (name + '.obj')}")
    return 0


# Further commands live in their own modules: each has add_parser(subparsers), which names
# the command, and sets run(args) -> exit status.
COMMAND_MODULES = [
    "shadelab.qa.check",      # shadelab check: two backends, one request, agreement figures
    "shadelab.qa.compare",    # shadelab compare: two image files, OIIO metrics and FLIP
    "shadelab.bench",      # shadelab bench / chart: speed against accuracy
    "shadelab.atlas",      # shadelab atlas: where the chapter's methods fail, and the fixes
    "shadelab.teach.dialects",    # shadelab shaders: a program stage, a chunk, a scene's uniforms
    "shadelab.teach.exercises",   # shadelab exercise list | start | check
    "shadelab.teach.explain",     # shadelab explain / docs: the chapter's equations -> lines
    "shadelab.teach.playground",  # shadelab playground: one self-contained WebGL2 page
    "shadelab.cli.doctor",     # shadelab doctor: will it render here, and if not, why
]
# the command words each module's add_parser names (tests/test_cli.py holds the two together)
COMMANDS = {"check": "shadelab.qa.check", "compare": "shadelab.qa.compare", "bench": "shadelab.bench",
            "chart": "shadelab.bench", "atlas": "shadelab.atlas", "shaders": "shadelab.teach.dialects",
            "exercise": "shadelab.teach.exercises", "explain": "shadelab.teach.explain",
            "docs": "shadelab.teach.explain", "playground": "shadelab.teach.playground",
            "doctor": "shadelab.cli.doctor"}


# options whose value may start with "-" (argparse would take "-3,2,4" for an option)
NUMERIC_OPTIONS = {"--light", "--attenuation", "--angle", "--shininess", "--sweep-angle", "--polygon-offset"}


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


def main(argv: list[str] | None = None) -> int:
    """Run one command line; its exit status is a row of shadelab.errors.EXIT_STATUSES (the user
    guide's "Exit statuses"). A command line that holds --json gets exactly one JSON object on
    stdout (shadelab.cli.jsonout), whatever ends it, but for --help, --version and a closed stdout."""

    from shadelab import errors as E
    from shadelab.cli import ignored, jsonout

    own = threading.current_thread() is threading.main_thread()   # handlers: the main thread only
    previous = {sig: signal.signal(sig, interrupts.handle) for sig in (signal.SIGTERM, signal.SIGINT)} if own else {}
    held = None
    try:
        try:
            argv = _join_numeric_values(list(sys.argv[1:] if argv is None else argv))
            if jsonout.asked(argv):      # before parsing: argparse's refusals are answered in JSON too
                held = jsonout.Held()
            command = next((a for a in argv if not a.startswith("-")), None)
            parser = build_parser(command)
            args = parser.parse_args(argv)
            if held is not None and not getattr(args, "json", False):   # --json was a value, not the flag
                text = held.release()        # (stdout is the real one again only once released)
                sys.stdout.write(text)
                held = None
            ignored.warn(parser, args)       # a flag this command's mode leaves with nothing to act on
            resolve_backend_flags(args)
            builtin = {"render": cmd_render, "scenes": cmd_scenes}
            # commands from COMMAND_MODULES set run with set_defaults(run=...)
            status, error = (builtin[args.command] if args.command in builtin else args.run)(args), None
        except UsageError as e:
            status, error = E.USAGE, str(e)
            print(f"{PROG}: error: {e}", file=sys.stderr)
        except (KeyboardInterrupt, Terminated) as e:
            signum = getattr(e, "signum", signal.SIGINT)
            files = sys.modules.get("shadelab.output.files")
            if files is not None:            # what a writer thread still had
                files.remove_live_temporaries()
            status, error = E.signalled(signum), f"interrupted by {signal.Signals(signum).name}"
            print(f"{PROG}: {error}", file=sys.stderr)
        except SystemExit:                   # --help, --version: the text asked for
            if held is not None:
                text = held.release()
                sys.stdout.write(text)
            raise
        except Exception as e:
            if isinstance(e, BrokenPipeError) and held is None:
                raise                        # stdout's reader left
            traceback.print_exc()
            status, error = E.INTERNAL, f"internal error: {type(e).__name__}: {e}"
        if held is not None:
            for sig in previous:             # the command has ended: its answer is written whole
                signal.signal(sig, signal.SIG_IGN)
            status = held.answer(status, error)
        return status
    except BrokenPipeError:              # stdout's reader left (| head): stop quietly, as SIGPIPE would
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())   # no second error at exit's flush
        return E.signalled(signal.SIGPIPE)
    finally:
        if held is not None:
            held.release()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
