"""shadelab check: render one request with two backends and measure how well they agree.

Figures (RGB, in 1/255 steps): the share of pixels within 1/255 and within 2/255, the
largest difference and the pixel where it sits, and the pixels covered by one backend but
not the other. Coverage is found without any backend-specific API: each backend renders the
request twice, with two different clear colours; a pixel no draw touched changes with the
clear colour, a covered pixel does not (no blending in these scenes).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import FAIL, OK, UsageError
from shadelab.qa import pixeldiff

if TYPE_CHECKING:
    import argparse

    from shadelab.scene import Scene

PROBE_CLEAR = (0.0, 1.0, 1.0, 0.0)   # a second clear colour; any value other than the scene's works


def render_with_coverage(backend_name: str, platform: str, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(uint8 RGB image, boolean coverage mask) for one backend."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    backend = get_backend(backend_name, platform)
    frame = build_frame(scene)
    image = backend.render(frame).to_uint8()[..., :3]
    probe_clear = PROBE_CLEAR if tuple(frame.clear_color) != PROBE_CLEAR else (1.0, 0.0, 1.0, 1.0)
    probe = backend.render(dataclasses.replace(frame, clear_color=probe_clear)).to_uint8()[..., :3]
    return image, np.all(image == probe, axis=-1)        # unchanged by the clear colour: covered


def agreement(a: np.ndarray, b: np.ndarray, cover_a: np.ndarray | None = None,
              cover_b: np.ndarray | None = None) -> dict:
    """Agreement of two (H, W, 3) uint8 images, per pixel on the largest channel difference."""
    if a.shape != b.shape:
        raise UsageError(f"images differ in size: {a.shape[1]}x{a.shape[0]} and {b.shape[1]}x{b.shape[0]}")
    d = pixeldiff.steps(a, b)
    max_diff, (x, y) = pixeldiff.largest(d)
    out = {
        "pixels": int(d.size),
        "within1": pixeldiff.share_within(d, 1),
        "within2": pixeldiff.share_within(d, 2),
        "max_diff": max_diff,
        "max_at": [x, y],                         # x from the left, y from the top
        "histogram": pixeldiff.histogram(d),
    }
    if cover_a is not None and cover_b is not None:
        out["coverage_diff"] = pixeldiff.coverage_difference(cover_a, cover_b)
    return out


def check(scene: Scene, backends: tuple[str, ...] = ("gl", "legacy"), platform: str = "egl") -> dict:
    (na, nb) = backends
    img_a, cov_a = render_with_coverage(na, platform, scene)
    img_b, cov_b = render_with_coverage(nb, platform, scene)
    result = agreement(img_a, img_b, cov_a, cov_b)
    result.update({"scene": scene.name, "backends": [na, nb], "platform": platform,
                   "size": [scene.width, scene.height]})
    return result


# ------------------------------------------------------------------------ the command

# the rule in one sentence, for --help and the user guide (tests/test_help_and_guide.py)
PASS_RULE = ("check passes (exit 0) when at least --min-within1 (default 99.9%) of the pixels are within 1/255, "
             "at least --min-within2 (default 0) within 2/255, none differs by more than --max-diff (default 3) "
             "255ths and, with --max-coverage-diff N, at most N pixels are covered by one backend only; else it "
             "fails (exit 1).")


def add_parser(sub: argparse._SubParsersAction) -> None:
    from shadelab import numbers
    from shadelab.request.flags import SCENE_HELP, add_render_flags

    c = sub.add_parser("check", help="render one request with two backends and print how well they agree",
                       description=PASS_RULE + " The FAIL lines go to stderr.")
    c.add_argument("scene", help=SCENE_HELP)
    c.add_argument("--backends", default="gl,legacy", metavar="A,B",
                   help="two backends (default gl,legacy); with --against, each one named is compared with the image")
    c.add_argument("--against", metavar="IMAGE",
                   help="compare with this 8-bit image file instead of a second backend (a literal run of the "
                        "chapter, scripts/chapter-literal, or another machine's render); no coverage figure")
    add_render_flags(c, backend=False)
    c.add_argument("--json", action="store_true", help="print the figures as JSON")
    c.add_argument("--min-within1", type=numbers.UNIT.flag("--min-within1"), default=0.999, metavar="P",
                   help="fail (exit 1) when fewer pixels than this share are within 1/255 (default 0.999)")
    c.add_argument("--min-within2", type=numbers.UNIT.flag("--min-within2"), default=0.0, metavar="P",
                   help="fail when fewer than this share are within 2/255 (default 0: no limit)")
    c.add_argument("--max-diff", type=numbers.STEPS.flag("--max-diff"), default=3, metavar="N",
                   help="fail when any pixel differs by more than N/255 (default 3)")
    c.add_argument("--max-coverage-diff", type=numbers.NON_NEGATIVE.flag("--max-coverage-diff"), default=None,
                   metavar="N", help="fail when more than N pixels differ in coverage (default: no limit)")
    c.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from shadelab.backends import BACKENDS
    from shadelab.request.flags import refusal, scene_for

    names = tuple(b.strip() for b in args.backends.split(","))
    wanted = "one or more" if args.against else "two"
    if (len(names) != 2 and not args.against) or not names or any(b not in BACKENDS for b in names):
        raise UsageError(f"--backends takes {wanted} of {', '.join(BACKENDS)} separated by commas, "
                         f"got {args.backends!r}")
    scene = scene_for(args, announce=not args.json)
    for name in names:              # before rendering: the setting refused, where it came from, the fix
        if (refused := refusal(args, scene, name, "--backends")) is not None:
            raise refused
    if args.against:
        target = read_rgb8(args.against)
        results = [against_image(scene, b, args.platform, target, args.against) for b in names]
    else:
        results = [check(scene, names, args.platform)]
    status = OK
    for r in results:
        failures = []
        if r["within1"] < args.min_within1:
            failures.append(f"within 1/255 {r['within1']:.4%} < {args.min_within1:.4%}")
        if r["within2"] < args.min_within2:
            failures.append(f"within 2/255 {r['within2']:.4%} < {args.min_within2:.4%}")
        if r["max_diff"] > args.max_diff:
            failures.append(f"max difference {r['max_diff']}/255 > {args.max_diff:g}/255")
        if args.max_coverage_diff is not None and r.get("coverage_diff", 0) > args.max_coverage_diff:
            failures.append(f"coverage differs on {r['coverage_diff']} pixels > {args.max_coverage_diff:g}")
        r["pass"] = not failures
        r["failures"] = failures
        status = status or (OK if r["pass"] else FAIL)
        if args.json:
            continue
        a, b = r["backends"]
        coverage = f", coverage differs on {r['coverage_diff']} pixels" if "coverage_diff" in r else ""
        print(f"{scene.name} {scene.width}x{scene.height} {a} vs {b} ({args.platform}): "
              f"within 1/255 {r['within1']:.4%}, within 2/255 {r['within2']:.4%}, "
              f"max {r['max_diff']}/255 at ({r['max_at'][0]}, {r['max_at'][1]}){coverage}")
        for f in failures:
            print(f"FAIL: {f}", file=sys.stderr)
    if args.json:   # one object: the one comparison's, or (--against, several backends) each in "results"
        one = results[0] if len(results) == 1 else {"pass": not status, "results": results}
        print(json.dumps(one, indent=2))
    return status


def read_rgb8(path: str) -> np.ndarray:
    """An 8-bit image file's RGB, (H, W, 3) uint8, top row first."""
    import OpenImageIO as oiio

    from shadelab.qa.compare import open_image

    buf = open_image(path)
    if buf.spec().format != oiio.UINT8 or buf.spec().nchannels < 3:
        raise UsageError(f"{path}: --against takes an 8-bit RGB or RGBA image")
    return np.asarray(buf.get_pixels(oiio.UINT8))[..., :3]


def against_image(scene: Scene, backend_name: str, platform: str, target: np.ndarray, label: str) -> dict:
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    image = get_backend(backend_name, platform).render(build_frame(scene)).to_uint8()[..., :3]
    result = agreement(image, target)
    result.update({"scene": scene.name, "backends": [backend_name, label], "platform": platform,
                   "size": [scene.width, scene.height]})
    return result
