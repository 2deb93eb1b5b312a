"""Comparing images: OpenImageIO's ImageBufAlgo.compare judged by idiff's rule, NVIDIA FLIP
(OpenImageIO's FLIP_diff) as a perceptual figure, diff maps. The reference set that the image
tests compare against lives in shadelab.qa.references.

    shadelab compare A B [--fail T] [--failpercent P] [--hardfail H] [--warn T] [--diff OUT]
                         [--flip] [--json] [--edges PX [--edge-contrast C] [--edge-failpercent Q]]

idiff's rule: a pixel "fails" when any channel differs by more than T; the pair fails when more
than P percent of the pixels fail, or any pixel differs by more than H. Images of different
sizes fail before anything is measured (OpenImageIO would compare them over the union of the
two windows, with black fill). Exit 0 pass (warnings included), 1 fail, 2 bad input.

Edges (--edges PX), for renders from another rasterizer: two rasterizers place an edge (a
silhouette, a line, a flat facet's border) up to a pixel apart, so the pixels beside it may
take the colour of either side. A pixel is *at an edge* when, in A or in B, the range (max - min,
largest channel) of its (2 PX + 1)-square neighbourhood exceeds C (a max and a min filter,
ImageBufAlgo.dilate and erode's values). Such a pixel may differ from its twin, but
  - its value must still lie within the range of the other image's neighbourhood, widened by T
    (what a shift of at most PX pixels can give; an inverted block or a new colour cannot), and
    is judged by idiff's rule on its distance outside that range;
  - the pixels at edges that differ by more than T are counted, and the pair fails when they are
    more than Q percent of the image.
Every other pixel is judged by idiff's rule on its plain difference, as without --edges.
(Skia Gold's Sobel matcher, gold-client/go/imgmatching/sobel, ignores the expected image's Sobel
edges entirely and bounds the rest by a count and a delta; here edges come from either image,
are counted and bounded, and must stay inside the other image's neighbourhood.)
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import FAIL, OK, UsageError
from shadelab.numbers import STEP
from shadelab.qa.pixeldiff import DIFF_SCALE, largest_channel

if TYPE_CHECKING:
    import argparse

    import OpenImageIO as oiio

# idiff's defaults: any difference at all fails, no percentage allowed, no hard limit
IDIFF_FAIL, IDIFF_WARN = 1e-6, 1e-6
# --edges: a neighbourhood whose range exceeds 32/255 holds an edge: more than the chapter's smooth
# shading changes across a 3x3 window away from an outline, less than the outlines span where two
# rasterizers' coverage differs (the drift of the references, shadelab.qa.references).
EDGE_CONTRAST = 0.125
EDGE_FAILPERCENT = 1.0     # at most 1% of the image may differ at edges
SRGB = "srgb_rec709_scene"   # the colour space OpenImageIO gives the 8-bit PNG files it reads


@dataclass(frozen=True)
class Thresholds:
    fail: float = IDIFF_FAIL            # a pixel fails when a channel differs by more than this
    failpercent: float = 0.0            # ... and the image fails when more than this % of pixels do
    hardfail: float | None = None       # ... or any single pixel differs by more than this
    warn: float = IDIFF_WARN
    warnpercent: float = 0.0
    edges: int | None = None            # judge pixels within this many pixels of an edge apart
    edge_contrast: float = EDGE_CONTRAST    # ... an edge: a neighbourhood range over this
    edge_failpercent: float = EDGE_FAILPERCENT  # ... at most this % of the image may differ there

    @classmethod
    def from_dict(cls, d: dict) -> Thresholds:
        return cls(**{k: d[k] for k in FIELDS if k in d})


FIELDS = ("fail", "failpercent", "hardfail", "warn", "warnpercent", "edges", "edge_contrast", "edge_failpercent")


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
    edge_groups: dict | None = None     # with thresholds.edges: the "edges" and "off_edges" groups
    flip_buf = None                     # not a field: the FLIP map itself, for flip_pixels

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
        text = (f"maxerror {self.maxerror:.5f} ({steps:.1f}/255) at ({w['x']}, {w['y']}) channel {w['channel']}, "
                f"nfail {self.nfail} ({pct:.3f}%), nwarn {self.nwarn}{flip}")
        return text + ("; " + edge_summary(self.edge_groups) if self.edge_groups else "")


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
        F = c.flip_buf = flip_map(A, B)
        attr = {a.name: a.value for a in F.spec().extra_attribs}
        c.flip_mean, c.flip_max = float(attr["FLIP:meanerror"]), float(attr["FLIP:maxerror"])
        c.flip_worst_pixel = {"x": int(attr["FLIP:maxx"]), "y": int(attr["FLIP:maxy"])}

    # 4. idiff's rule (with --edges: on each pixel's judged error, and the count at edges bounded)
    if th.edges is not None:
        return judge_with_edges(c, A, B, th)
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


# ------------------------------------------------------------------------------ edges

def neighbourhood_range(buf: oiio.ImageBuf, px: int) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of each channel over the (2 px + 1)-square neighbourhood of every pixel,
    clipped at the image's border: what ImageBufAlgo.erode and dilate give, through SciPy's
    separable min and max filters (the same values, a quarter of the time). Two (H, W, C) float32."""
    import OpenImageIO as oiio
    from scipy import ndimage

    a = np.asarray(buf.get_pixels(oiio.FLOAT))
    k = (2 * px + 1, 2 * px + 1, 1)
    return (ndimage.minimum_filter(a, size=k, mode="nearest"),
            ndimage.maximum_filter(a, size=k, mode="nearest"))


def spread(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(H, W): a neighbourhood's range (max - min), its largest channel."""
    return largest_channel(hi - lo)


def edge_zone(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray,
              contrast: float) -> np.ndarray:
    """(H, W) bool: the pixels whose neighbourhood spread exceeds `contrast` in A or in B (the
    pixels within px of an edge in either image)."""
    return (spread(lo_a, hi_a) > contrast) | (spread(lo_b, hi_b) > contrast)


def outside_neighbourhood(a: np.ndarray, b: np.ndarray, lo_a: np.ndarray, hi_a: np.ndarray,
                          lo_b: np.ndarray, hi_b: np.ndarray) -> np.ndarray:
    """(H, W): how far B's pixel lies outside the range of A's neighbourhood, or A's outside B's,
    whichever is further (largest channel; 0 inside). What a shift of at most px pixels gives
    is 0; a colour neither image has nearby is not."""
    out = np.maximum(np.maximum(lo_a - b, b - hi_a), np.maximum(lo_b - a, a - hi_b))
    return np.maximum(largest_channel(out), 0.0)


def _worst(err: np.ndarray, mask: np.ndarray) -> dict | None:
    if not mask.any():
        return None
    e = np.where(mask, err, -1.0)
    y, x = np.unravel_index(int(np.argmax(e)), e.shape)
    return {"x": int(x), "y": int(y), "error": float(err[y, x])}


def edge_groups(A: oiio.ImageBuf, B: oiio.ImageBuf, th: Thresholds) -> tuple[dict, np.ndarray, np.ndarray]:
    """The figures of the two groups --edges judges apart, and per pixel the error idiff's rule
    judges (the plain difference off edges, the distance outside the neighbourhood at edges) and
    the edge mask: (groups, (H, W) judged error, (H, W) bool)."""
    import OpenImageIO as oiio

    a, b = np.asarray(A.get_pixels(oiio.FLOAT)), np.asarray(B.get_pixels(oiio.FLOAT))
    lo_a, hi_a = neighbourhood_range(A, th.edges)
    lo_b, hi_b = neighbourhood_range(B, th.edges)
    zone = edge_zone(lo_a, hi_a, lo_b, hi_b, th.edge_contrast)
    d = largest_channel(np.abs(a - b))
    outside = outside_neighbourhood(a, b, lo_a, hi_a, lo_b, hi_b)
    judged = np.where(zone, outside, d)
    off = ~zone
    n = d.size
    differ = zone & (d > th.fail)
    groups = {
        "px": th.edges, "contrast": th.edge_contrast,
        "edges": {"npixels": int(zone.sum()), "ndiffer": int(differ.sum()),
                  "differ_percent": 100.0 * int(differ.sum()) / n, "allowed_percent": th.edge_failpercent,
                  "maxerror": float(d[zone].max()) if zone.any() else 0.0,
                  "nfail": int((zone & (outside > th.fail)).sum()),
                  "outside_maxerror": float(outside[zone].max()) if zone.any() else 0.0,
                  "worst_pixel": _worst(outside, zone)},
        "off_edges": {"npixels": int(off.sum()), "nfail": int((off & (d > th.fail)).sum()),
                      "nwarn": int((off & (d > th.warn)).sum()),
                      "maxerror": float(d[off].max()) if off.any() else 0.0,
                      "meanerror": float(d[off].mean()) if off.any() else 0.0,
                      "worst_pixel": _worst(d, off)},
    }
    return groups, judged, zone


def judge_with_edges(c: Comparison, A: oiio.ImageBuf, B: oiio.ImageBuf, th: Thresholds) -> Comparison:
    """idiff's rule on each pixel's judged error, and the pixels that differ at edges bounded."""
    g, judged, _ = edge_groups(A, B, th)
    c.edge_groups = g
    n = c.npixels
    nfail = int((judged > th.fail).sum())
    e, o = g["edges"], g["off_edges"]
    if nfail > th.failpercent / 100.0 * n:
        c.reason = (f"{nfail} pixels ({100.0 * nfail / n:.3f}%) fail ({o['nfail']} off edges differ by more "
                    f"than {th.fail:g}, {e['nfail']} at edges lie more than {th.fail:g} outside the other "
                    f"image's neighbourhood), allowed {th.failpercent:g}%")
    elif th.hardfail is not None and judged.max() > th.hardfail:
        c.reason = f"judged error {float(judged.max()):g} exceeds the hard limit {th.hardfail:g}"
    elif e["ndiffer"] > th.edge_failpercent / 100.0 * n:
        c.reason = (f"{e['ndiffer']} pixels at edges ({e['differ_percent']:.3f}%) differ by more than "
                    f"{th.fail:g}, allowed {th.edge_failpercent:g}%")
    else:
        c.passed = True
        nwarn = int((judged > th.warn).sum())
        warned = nwarn > th.warnpercent / 100.0 * n
        c.verdict = "warn" if warned else "pass"
        c.reason = (f"{nwarn} pixels differ by more than {th.warn:g} (edges excused: "
                    f"{e['ndiffer']} differ there)" if warned else "match")
    return c


def edge_summary(g: dict) -> str:
    e, o = g["edges"], g["off_edges"]
    return (f"edges ({g['px']} px, contrast {g['contrast']:.4g}): {e['npixels']} px, {e['ndiffer']} differ "
            f"({e['differ_percent']:.3f}%, allowed {e['allowed_percent']:g}%), {e['nfail']} outside the "
            f"neighbourhood (max {e['outside_maxerror'] * 255:.1f}/255); off edges: nfail {o['nfail']}, "
            f"maxerror {o['maxerror'] * 255:.1f}/255")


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


def flip_pixels(A: oiio.ImageBuf, B: oiio.ImageBuf, F: oiio.ImageBuf | None = None) -> np.ndarray:
    """The FLIP map coloured with magma, as FLIP's own tool shows it (`F`: the map, if
    compare_bufs made it already)."""
    import OpenImageIO as oiio

    F = oiio.ImageBufAlgo.color_map(flip_map(A, B) if F is None else F, 0, "magma")
    return np.clip(np.asarray(F.get_pixels(oiio.FLOAT)), 0.0, 1.0)


def write_pixels(path: Path | str, pixels: np.ndarray) -> None:
    """An (H, W, 3) image through shadelab.output.files' atomic writer (8-bit for .png)."""
    from shadelab.output.files import AtomicOutput

    AtomicOutput(str(path)).commit(pixels)


def flip_path(diff_path: Path | str) -> Path:
    p = Path(diff_path)
    return p.with_name(f"{p.stem}.flip{p.suffix}")


# -------------------------------------------------------------------------- the command

# the rule in one sentence, for --help and the user guide (tests/test_help_and_guide.py)
PASS_RULE = ("compare passes (exit 0) when the two images have one size and at most --failpercent percent "
             "(default 0) of the pixels have a channel differing by more than --fail (default 1e-6, idiff's: "
             "any difference fails) and none by more than --hardfail, with --edges judging the pixels near an "
             "edge apart; else it fails (exit 1).")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    from shadelab import numbers

    c = subparsers.add_parser(
        "compare", help="compare two images (OpenImageIO metrics, idiff's rule, NVIDIA FLIP)",
        description=PASS_RULE + " Exit 2 for bad input.")
    c.add_argument("a", metavar="A", help="reference image")
    c.add_argument("b", metavar="B", help="test image")
    c.add_argument("--fail", type=numbers.NON_NEGATIVE.flag("--fail"), default=IDIFF_FAIL, metavar="T",
                   help="a pixel fails when a channel differs by more than T (default 1e-6)")
    c.add_argument("--failpercent", type=numbers.PERCENT.flag("--failpercent"), default=0.0, metavar="P",
                   help="the images fail when more than P percent of the pixels fail (default 0)")
    c.add_argument("--hardfail", type=numbers.NON_NEGATIVE.flag("--hardfail"), default=None, metavar="H",
                   help="the images fail when any pixel differs by more than H (default: no limit)")
    c.add_argument("--warn", type=numbers.NON_NEGATIVE.flag("--warn"), default=IDIFF_WARN, metavar="T",
                   help="a pixel warns when a channel differs by more than T (default 1e-6)")
    c.add_argument("--diff", metavar="OUT", help="write |A - B| x 16 here (and, with --flip, the FLIP map "
                                                 "beside it as OUT's name with .flip before the extension)")
    c.add_argument("--flip", action="store_true", help="with --diff, also write the FLIP map (magma)")
    c.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    c.add_argument("--edges", type=numbers.EDGE_PIXELS.flag("--edges"), default=None, metavar="PX",
                   help="judge the pixels within PX pixels of an edge in either image apart: they may "
                        "differ, within the other image's PX-neighbourhood, and their count is bounded")
    c.add_argument("--edge-contrast", type=numbers.NON_NEGATIVE.flag("--edge-contrast"), default=EDGE_CONTRAST,
                   metavar="C",
                   help=f"with --edges: an edge is a neighbourhood whose range exceeds C (default {EDGE_CONTRAST:g})")
    c.add_argument("--edge-failpercent", type=numbers.PERCENT.flag("--edge-failpercent"), default=EDGE_FAILPERCENT,
                   metavar="Q", help="with --edges: fail when more than Q percent of the pixels differ by more "
                                     f"than T at edges (default {EDGE_FAILPERCENT:g})")
    c.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from shadelab.output.files import AtomicOutput

    th = Thresholds(fail=args.fail, failpercent=args.failpercent, hardfail=args.hardfail, warn=args.warn,
                    edges=args.edges, edge_contrast=args.edge_contrast, edge_failpercent=args.edge_failpercent)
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
                outs[1].commit(flip_pixels(A, B, c.flip_buf))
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
        if c.edge_groups:
            print(f"  {edge_summary(c.edge_groups)}")
    # the verdict line, PASS, WARN or FAIL, goes to stderr on every path: stdout holds the figures
    # (or --json's one object, which has the verdict too)
    if c.passed:
        print(f"{c.verdict.upper()}: {c.reason}", file=sys.stderr)
        return OK
    print(f"FAIL: {c.reason}{rounding_hint(A, B, th, c, args)}", file=sys.stderr)
    return FAIL


def rounding_hint(A, B, th: Thresholds, c: Comparison, args: argparse.Namespace) -> str:
    """For a failure that one 8-bit step (1/255, the rounding of a channel) explains: the --fail
    that passes it, found by judging again with it; else ""."""
    one_step = math.ceil(STEP * 1e4) / 1e4        # 0.004: the smallest 4-digit T over 1/255
    if not c.metrics or th.edges is not None or th.fail >= one_step or c.maxerror > one_step:
        return ""
    if not compare_bufs(A, B, replace(th, fail=one_step), args.a, args.b).passed:
        return ""
    return (f"; every difference is within one 8-bit step (1/255): --fail {one_step:g} passes "
            "(shadelab check, which renders the two itself, allows such steps: its rule is in check --help)")
