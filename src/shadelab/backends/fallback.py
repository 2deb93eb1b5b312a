"""The backend a render uses: the one the user named, or else the default's roads in turn.

    gl on EGL     the default
    gl on OSMesa  the same Mesa, llvmpipe, and the same shaders, without EGL
    numpy         the reference rasterizer, no GL at all

A backend or platform named on the command line is used as named: when it cannot start, its
ContextError (the real cause, shadelab.backends.glprobe) ends the command. Left to the default, a road
that cannot start gives way to the next, and one `shadelab: warning:` line says what failed,
what was used instead, and how to fix the first. The default road costs nothing more when it
starts: the next roads are tried only after it failed.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from shadelab.backends.glprobe import ContextError

ROADS = (("gl", "egl"), ("gl", "osmesa"), ("numpy", "egl"))
LABEL = {("gl", "egl"): "the gl backend on EGL", ("gl", "osmesa"): "the gl backend on OSMesa",
         ("numpy", "egl"): "the numpy backend (no GL)"}


def open_backend(args: argparse.Namespace) -> tuple[Any, bool]:
    """(backend, fell_back): the backend for this render, and whether the default gave way."""
    from shadelab.backends import get_backend

    if getattr(args, "named", True):       # a choice the user made (or a caller that resolved none)
        return get_backend(args.backend, args.platform), False
    failed: list[tuple[tuple[str, str], ContextError]] = []
    for road in ROADS:
        try:
            backend = get_backend(*road)
        except ContextError as e:
            failed.append((road, e))
            continue
        if failed:
            print(warning(failed, road), file=sys.stderr)
        return backend, bool(failed)
    raise failed[0][1]


def warning(failed: list, used: tuple[str, str]) -> str:
    (first, error), *others = failed
    also = "".join(f"; {LABEL[road]} failed too ({'the same cause' if e.cause == error.cause else e.cause})"
                   for road, e in others)
    fix = f"; to fix {first[1].replace('egl', 'EGL')}: {error.fix}" if error.fix else ""
    return (f"shadelab: warning: {LABEL[first]} cannot start ({error.cause}){also}; "
            f"rendered with {LABEL[used]} instead{fix}")
