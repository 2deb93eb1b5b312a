"""No flag is taken and ignored: where a command's mode leaves a flag with nothing to act on, the
flag gets one `shadelab: warning: flag-ignored:` line on stderr before the command runs.

`RULES` holds, for each command, when each of its flags acts on nothing, and why; `given` finds
the flags the command line set (a value other than the parser's default), so a flag left at its
default is never warned of. `shadelab render`'s own flags are judged against the picture in
shadelab.request.flags.warn_flags; tests/test_flags.py holds every command's flags to these rules.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

MODE = "flag-ignored"


def render_dests() -> tuple[str, ...]:
    """The dests of shadelab.request.flags.add_render_flags (without --backend)."""
    from shadelab.request.flags import add_render_flags

    p = argparse.ArgumentParser(add_help=False)
    add_render_flags(p, backend=False)
    return tuple(a.dest for a in p._actions if a.option_strings)


def _shaders(a: argparse.Namespace) -> list[tuple[tuple, str]]:
    """shaders runs one of its modes, in the order of teach.dialects.run: --chunk, --list without
    PROGRAM, --uniforms SCENE, PROGRAM's files (--list) or its source."""
    render = render_dests()
    if not (a.chunk or a.list or a.program):
        return []                        # refused: shaders names a PROGRAM, --chunk or --list
    if a.chunk:
        return [(("program", "stage", "list", "uniforms", *render),
                 "--chunk NAME prints that chunk's GLSL (with --dialect, --profile, --line-map)")]
    if a.list and not a.program:
        return [(("stage", "dialect", "profile", "line_map", "uniforms", *render),
                 "--list without PROGRAM lists the programs and chunks")]
    if a.uniforms and a.program:
        return [(("stage", "dialect", "list", "line_map", "platform"),
                 "--uniforms SCENE prints the uniforms PROGRAM's draws set, as JSON (with --profile and the "
                 "render flags)"),
                (("interpolation", "depth_bits", "shadow_blend", "polygon_offset"),
                 "it sets GL state of the draw (rasterisation, depth buffer, blending), not a uniform, and "
                 "--uniforms prints the uniforms only")]
    out = [(render, "the render flags set the uniforms of --uniforms SCENE; without it shaders prints GLSL "
                    "source, which they do not change")]
    if a.list:
        out.append((("line_map",), "--list prints the files of PROGRAM's stages, not their lines"))
    return out


def _check(a: argparse.Namespace) -> list[tuple[tuple, str]]:
    return [(("max_coverage_diff",), "--against IMAGE has no coverage figure (an image file has no "
                                     "coverage)")] if a.against else []


def _compare(a: argparse.Namespace) -> list[tuple[tuple, str]]:
    out = []
    if not a.diff:
        out.append((("flip",), "--flip writes the FLIP map beside --diff OUT; without --diff nothing is written"))
    if a.edges is None:
        out.append((("edge_contrast", "edge_failpercent"), "they judge the pixels near an edge, with --edges PX"))
    return out


def _atlas(a: argparse.Namespace) -> list[tuple[tuple, str]]:
    return [(("modes", "quick", "out"), "--list prints the modes' ids and titles and runs none")] if a.list else []


def _bench(a: argparse.Namespace) -> list[tuple[tuple, str]]:
    if a.meshes:
        return [(("scenes", "backends", "sizes", "no_progress", "sensitivity", "references", "stacks"),
                 "--meshes runs the mesh rows instead of the sweep (with --quick and --out only)")]
    if a.sensitivity:
        return [(("quick", "backends", "sizes"),
                 "--sensitivity measures the reference tests instead of the sweep (with --scenes, --references, "
                 "--stacks, --no-progress and --out)")]
    return [(("references", "stacks"), "they choose what --sensitivity measures; without it bench runs the sweep")]


def _playground(a: argparse.Namespace) -> list[tuple[tuple, str]]:
    if a.measure:
        return [(("output",), "--measure writes no page")]
    return [(("record",), "--record records what --measure measures; without it a page is written")]


RULES: dict[str, Callable[[argparse.Namespace], list]] = {
    "shaders": _shaders, "check": _check, "compare": _compare, "atlas": _atlas, "bench": _bench,
    "playground": _playground,
}


def given(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, str]:
    """{dest: the flag as written} for each option or positional of args.command set to a value
    other than its default."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[args.command]
    out = {}
    for action in sub._actions:
        if action.dest in ("help", argparse.SUPPRESS) or not hasattr(args, action.dest):
            continue
        value = getattr(args, action.dest)
        if value == action.default or (not action.option_strings and value in ([], None)):
            continue
        if not action.option_strings:
            out[action.dest] = action.metavar or action.dest.upper()
            continue
        flag = next((o for o in action.option_strings if o.startswith("--")), action.option_strings[0])
        if isinstance(action, argparse.BooleanOptionalAction) and value is False:
            flag = "--no-" + flag[2:]
        out[action.dest] = flag
    return out


def findings(parser: argparse.ArgumentParser, args: argparse.Namespace) -> list[str]:
    """The warning lines for this command line: one per ignored flag, in the parser's order."""
    rule = RULES.get(args.command)
    if rule is None:
        return []
    set_ = given(parser, args)
    lines, seen = [], set()
    for dests, why in rule(args):
        for dest in dests:
            if dest in set_ and dest not in seen:
                seen.add(dest)
                lines.append(f"shadelab: warning: {MODE}: {set_[dest]} changes nothing here: {why}")
    return lines


def warn(parser: argparse.ArgumentParser, args: argparse.Namespace) -> list[str]:
    """Print findings' lines on stderr; return them."""
    lines = findings(parser, args)
    for line in lines:
        print(line, file=sys.stderr)
    return lines
