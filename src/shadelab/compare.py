"""Comparing images: OpenImageIO's ImageBufAlgo.compare judged by idiff's rule, NVIDIA FLIP
(OpenImageIO's FLIP_diff) as a perceptual figure, diff maps. The reference set that the image
tests compare against lives in shadelab.references.

    shadelab compare A B [--fail T] [--failpercent P] [--hardfail H] [--warn T] [--diff OUT]
                         [--flip] [--json]

idiff's rule: a pixel "fails" when any channel differs by more than T; the pair fails when more
than P percent of the pixels fail, or any pixel differs by more than H. Images of different
sizes fail before anything is measured (OpenImageIO would compare them over the union of the
two windows, with black fill). Exit 0 pass (warnings included), 1 fail, 2 bad input.
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import UsageError

if TYPE_CHECKING:
    import argparse

    import OpenImageIO as oiio

# idiff's defaults: any difference at all fails, no percentage allowed, no hard limit
IDIFF_FAIL, IDIFF_WARN = 1e-6, 1e-6
SRGB = "srgb_rec709_scene"   # the colour space OpenImageIO gives the 8-bit PNG files it reads
DIFF_SCALE = 16.0          # the diff image shows |A - B| x 16, as Blender's report and idiff -scale


@dataclass(frozen=True)
class Thresholds:
    fail: float = IDIFF_FAIL            # a pixel fails when a channel differs by more than this
    failpercent: float = 0.0            # ... and the image fails when more than this % of pixels do
    hardfail: float | None = None       # ... or any single pixel differs by more than this
    warn: float = IDIFF_WARN
    warnpercent: float = 0.0

    @classmethod
    def from_dict(cls, d: dict) -> Thresholds:
        return cls(**{k: d[k] for k in ("fail", "failpercent", "hardfail", "warn", "warnpercent") if k in d})


@dataclass
class Comparison:
    """The figures of one comparison; `metrics` is False when the sizes (or channels) differ."""
    a: str
    b: str
    thresholds: Thresholds
    passed: bool = False
    verdict: str = "fail"               # pass | warn | fail
    reason: str = ""
    width: int = 0
    height: int = 0
    channels: int = 0
    npixels: int = 0
    metrics: bool = False
    maxerror: float | None = None
    meanerror: float | None = None
    rms_error: float | None = None
    PSNR: float | None = None           # None when identical (infinite)
    nfail: int | None = None
    nwarn: int | None = None
    worst_pixel: dict | None = None     # {"x", "y", "channel", "error"}
    flip_mean: float | None = None
    flip_max: float | None = None
    flip_worst_pixel: dict | None = None
    sizes: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        d = asdict(self)
        d["thresholds"] = asdict(self.thresholds)
        d.pop("metrics")
        return d

    def summary(self) -> str:
        if not self.metrics:
            return self.reason
        steps = self.maxerror * 255.0
        pct = 100.0 * self.nfail / self.npixels
        w = self.worst_pixel
        flip = "" if self.flip_mean is None else f", FLIP mean {self.flip_mean:.5f} max {self.flip_max:.4f}"
        return (f"maxerror {self.maxerror:.5f} ({steps:.1f}/255) at ({w['x']}, {w['y']}) channel {w['channel']}, "
                f"nfail {self.nfail} ({pct:.3f}%), nwarn {self.nwarn}{flip}")


# ------------------------------------------------------------------------------ images

def open_image(path: Path | str) -> oiio.ImageBuf:
    """The file read fully into an ImageBuf; UsageError (exit 2) when missing or unreadable."""
    import OpenImageIO as oiio

    path = str(path)
    if not os.path.exists(path):
        raise UsageError(f"cannot read image {path}: no such file")
    if os.path.isdir(path):
        raise UsageError(f"cannot read image {path}: it is a directory")
    buf = oiio.ImageBuf(path)
    if buf.has_error or not buf.read(force=True) or buf.has_error:
        msg = " ".join((buf.geterror() or oiio.geterror() or "unreadable").split())
        raise UsageError(f"cannot read image {path}: {msg}")
    if buf.spec().depth > 1:
        raise UsageError(f"cannot read image {path}: volume images are not supported")
    return buf


def buf_from_array(pixels: np.ndarray) -> oiio.ImageBuf:
    """An ImageBuf holding an (H, W, C) array: uint8 stays 8-bit, anything else float."""
    import OpenImageIO as oiio

    pixels = np.ascontiguousarray(pixels)
    h, w, c = pixels.shape
    fmt = oiio.UINT8 if pixels.dtype == np.uint8 else oiio.FLOAT
    if fmt == oiio.FLOAT:
        pixels = pixels.astype(np.float32)
    spec = oiio.ImageSpec(w, h, c, fmt)
    if fmt == oiio.UINT8:   # framebuffer bytes are display values, as an 8-bit PNG file says
        spec.attribute("oiio:ColorSpace", SRGB)
    buf = oiio.ImageBuf(spec)
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, c), pixels)
    return buf


def _rgb(buf):
    """Three channels for FLIP: the first three, or grey replicated."""
    import OpenImageIO as oiio

    n = buf.spec().nchannels
    return oiio.ImageBufAlgo.channels(buf, (0, 1, 2) if n >= 3 else (0, 0, 0))


def _is_float(buf) -> bool:
    import OpenImageIO as oiio
    return buf.spec().format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE)


# --------------------------------------------------------------------------- comparing

def compare_bufs(A: oiio.ImageBuf, B: oiio.ImageBuf, th: Thresholds, name_a: str = "A", name_b: str = "B",
                 flip: bool = True) -> Comparison:
    """ImageBufAlgo.compare with idiff's rule, plus FLIP's mean and max when `flip`."""
    import OpenImageIO as oiio

    sa, sb = A.spec(), B.spec()
    c = Comparison(name_a, name_b, th, sizes={"a": [sa.width, sa.height, sa.nchannels],
                                              "b": [sb.width, sb.height, sb.nchannels]})
    # 1. shape first: OIIO would compare different sizes over the union, with black fill
    if (sa.width, sa.height) != (sb.width, sb.height):
        c.reason = (f"different sizes: {name_a} is {sa.width}x{sa.height}, "
                    f"{name_b} is {sb.width}x{sb.height}")
        return c
    if sa.nchannels != sb.nchannels:
        c.reason = (f"different channel counts: {name_a} has {sa.nchannels}, {name_b} has {sb.nchannels}")
        return c
    c.width, c.height, c.channels = sa.width, sa.height, sa.nchannels
    c.npixels = sa.width * sa.height

    # 2. OIIO's figures; a pixel counts once in nfail/nwarn if any channel is over
    # (CompareResults.error is set whenever a pixel fails, so it is no error flag: check the buffers)
    r = oiio.ImageBufAlgo.compare(A, B, th.fail, th.warn)
    if A.has_error or B.has_error:
        msg = " ".join((A.geterror() or B.geterror()).split())
        raise UsageError(f"cannot compare {name_a} and {name_b}: {msg}")
    c.metrics = True
    c.maxerror, c.meanerror, c.rms_error = float(r.maxerror), float(r.meanerror), float(r.rms_error)
    c.PSNR = float(r.PSNR) if math.isfinite(r.PSNR) else None
    c.nfail, c.nwarn = int(r.nfail), int(r.nwarn)
    c.worst_pixel = {"x": int(r.maxx), "y": int(r.maxy), "channel": int(r.maxc), "error": c.maxerror}

    # 3. FLIP (LDR for 8-bit files, HDR for float ones) as a perceptual figure
    if flip:
        F = flip_map(A, B)
        attr = {a.name: a.value for a in F.spec().extra_attribs}
        c.flip_mean, c.flip_max = float(attr["FLIP:meanerror"]), float(attr["FLIP:maxerror"])
        c.flip_worst_pixel = {"x": int(attr["FLIP:maxx"]), "y": int(attr["FLIP:maxy"])}

    # 4. idiff's rule
    allowed = th.failpercent / 100.0 * c.npixels
    if c.nfail > allowed:
        c.reason = (f"{c.nfail} pixels ({100.0 * c.nfail / c.npixels:.3f}%) differ by more than "
                    f"{th.fail:g}, allowed {th.failpercent:g}%")
    elif th.hardfail is not None and c.maxerror > th.hardfail:
        c.reason = f"maxerror {c.maxerror:g} exceeds the hard limit {th.hardfail:g}"
    else:
        c.passed = True
        warned = c.nwarn > th.warnpercent / 100.0 * c.npixels
        c.verdict = "warn" if warned else "pass"
        c.reason = (f"{c.nwarn} pixels differ by more than {th.warn:g}" if warned else "match")
    return c


def flip_map(A: oiio.ImageBuf, B: oiio.ImageBuf) -> oiio.ImageBuf:
    """NVIDIA FLIP's per-pixel error (one float channel, 0..1), reference A, test B."""
    import OpenImageIO as oiio

    hdr = 1 if (_is_float(A) or _is_float(B)) else 0
    ref, test = _rgb(A), _rgb(B)
    # FLIP_diff converts each input from the colour space it is tagged with: judge the two
    # pixel arrays as the same kind of values (the reference's), or identical pixels differ
    cs = A.spec().getattribute("oiio:ColorSpace")
    for buf in (ref, test):
        if cs:
            buf.specmod().attribute("oiio:ColorSpace", cs)
        else:
            buf.specmod().erase_attribute("oiio:ColorSpace")
    F = oiio.ImageBufAlgo.FLIP_diff(ref, test, hdr=hdr)
    if F.has_error:
        raise UsageError(f"FLIP failed: {' '.join(F.geterror().split())}")
    return F


def diff_pixels(A: oiio.ImageBuf, B: oiio.ImageBuf) -> np.ndarray:
    """|A - B| x 16, clamped to [0, 1], first three channels (or grey): what a person can see."""
    import OpenImageIO as oiio

    d = oiio.ImageBufAlgo.absdiff(_rgb(A), _rgb(B))
    d = oiio.ImageBufAlgo.mul(d, DIFF_SCALE)
    return np.clip(np.asarray(d.get_pixels(oiio.FLOAT)), 0.0, 1.0)


def flip_pixels(A: oiio.ImageBuf, B: oiio.ImageBuf) -> np.ndarray:
    """The FLIP map coloured with magma, as FLIP's own tool shows it."""
    import OpenImageIO as oiio

    F = oiio.ImageBufAlgo.color_map(flip_map(A, B), 0, "magma")
    return np.clip(np.asarray(F.get_pixels(oiio.FLOAT)), 0.0, 1.0)


def write_pixels(path: Path | str, pixels: np.ndarray) -> None:
    """An (H, W, 3) image through shadelab.files' atomic writer (8-bit for .png)."""
    from shadelab.files import AtomicOutput

    AtomicOutput(str(path)).commit(pixels)


def flip_path(diff_path: Path | str) -> Path:
    p = Path(diff_path)
    return p.with_name(f"{p.stem}.flip{p.suffix}")


# -------------------------------------------------------------------------- the command

def add_parser(subparsers: argparse._SubParsersAction) -> None:
    from shadelab.request import parse_number

    c = subparsers.add_parser(
        "compare", help="compare two images (OpenImageIO metrics, idiff's rule, NVIDIA FLIP)",
        description="Exit 0 when the images pass, 1 when they fail (different sizes fail first), "
                    "2 for bad input. Defaults are idiff's: any difference fails.")
    c.add_argument("a", metavar="A", help="reference image")
    c.add_argument("b", metavar="B", help="test image")
    c.add_argument("--fail", type=parse_number("--fail", 0), default=IDIFF_FAIL, metavar="T",
                   help="a pixel fails when a channel differs by more than T (default 1e-6)")
    c.add_argument("--failpercent", type=parse_number("--failpercent", 0, 100), default=0.0, metavar="P",
                   help="the images fail when more than P percent of the pixels fail (default 0)")
    c.add_argument("--hardfail", type=parse_number("--hardfail", 0), default=None, metavar="H",
                   help="the images fail when any pixel differs by more than H (default: no limit)")
    c.add_argument("--warn", type=parse_number("--warn", 0), default=IDIFF_WARN, metavar="T",
                   help="a pixel warns when a channel differs by more than T (default 1e-6)")
    c.add_argument("--diff", metavar="OUT", help="write |A - B| x 16 here (and, with --flip, the FLIP map "
                                                 "beside it as OUT's name with .flip before the extension)")
    c.add_argument("--flip", action="store_true", help="with --diff, also write the FLIP map (magma)")
    c.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    c.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from shadelab.files import AtomicOutput

    th = Thresholds(fail=args.fail, failpercent=args.failpercent, hardfail=args.hardfail, warn=args.warn)
    A, B = open_image(args.a), open_image(args.b)
    # the outputs are reserved before the work, so an unwritable path fails fast (exit 2)
    outs = []
    if args.diff:
        outs.append(AtomicOutput(args.diff))
        if args.flip:
            outs.append(AtomicOutput(str(flip_path(args.diff))))
    try:
        c = compare_bufs(A, B, th, args.a, args.b)
        if c.metrics and outs:
            outs[0].commit(diff_pixels(A, B))
            if len(outs) > 1:
                outs[1].commit(flip_pixels(A, B))
        else:
            for o in outs:
                o.abort()
    except BaseException:
        for o in outs:
            o.abort()
        raise
    if args.json:
        print(json.dumps(c.to_json(), indent=2))
    elif c.metrics:
        w = c.worst_pixel
        psnr = "inf" if c.PSNR is None else f"{c.PSNR:.2f}"
        print(f"{args.a} vs {args.b}: {c.width}x{c.height}, {c.channels} channels")
        print(f"  maxerror {c.maxerror:.6f} ({c.maxerror * 255:.1f}/255) at ({w['x']}, {w['y']}) "
              f"channel {w['channel']}")
        print(f"  meanerror {c.meanerror:.6g}  rms_error {c.rms_error:.6g}  PSNR {psnr} dB")
        print(f"  nfail {c.nfail} of {c.npixels} pixels over {th.fail:g}; nwarn {c.nwarn} over {th.warn:g}")
        print(f"  FLIP mean {c.flip_mean:.6f}  max {c.flip_max:.6f} at "
              f"({c.flip_worst_pixel['x']}, {c.flip_worst_pixel['y']})")
    if c.passed:
        print(f"{c.verdict.upper()}: {c.reason}", file=sys.stdout if not args.json else sys.stderr)
        return 0
    print(f"FAIL: {c.reason}", file=sys.stderr)
    return 1
