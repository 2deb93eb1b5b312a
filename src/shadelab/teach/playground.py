"""shadelab playground [-o FILE.html]: one self-contained HTML file, WebGL2, the chapter's scenes.

The page (templates/playground.html, filled with teach/playground/'s CSS and its JavaScript files,
joined in the order of JS_FILES, inlined) holds every glsl/ file verbatim, one <script type="x-shader/x-glsl"
data-path=...> each, and splices them by the include rule of shadelab.shaders (preludes, overlays,
each chunk once); the chapter's scenes as data; and
the pipeline in JavaScript: the matrices in float32 in Mesa's order (glmath.py), gluSphere in
Mesa's triangle order (geometry.py), the paint body (frame.py) and the uniforms (backends/gl.py).
Nothing is fetched: no network. The URL sets every control:

    ?scene=S&size=WxH&shading=gouraud|phong|flat&specular_model=blinn|phong&light=x,y,z[,w]
     &brillo=0..128&especular=0|1&lighting=0|1&angle=DEG&tessellation=N|SxT&axes=0|1&marker=0|1
     &attenuation=kc,kl,kq&profile=plain|exact&bare=1&lesson=NAME&code=EDITS

`code=` is the permalink's: the editor's edits (a lesson's chunk, or the free editor's files) as
the JSON {lesson, edits} compressed with deflate-raw and written in base64url (link.js). A page
opened with it shows those edits before the ones the browser keeps, and leaves those as they were.
The URL carries them while code= takes at most 8000 characters (RFC 9110 section 4.1's least
length a server takes); past that the URL leaves them out and the page says so beside the link.
Once inflated it may hold at most 1 MiB (the file `shadelab exercise check` reads); a code= that is
broken, hostile or for another lesson is one line in the log, and the page opens as without it. The
download saves the lesson's chunk as NAME.glsl, the file `shadelab exercise check NAME DIR` reads.
The "same picture" line is the `shadelab render` command of the canvas with only the flags that
change the picture: those whose value is not the scene's own, less those shadelab render's rule
(request.warnings.flag_findings, written into the page by unchanging_flags) finds change nothing.

`lesson=NAME` opens an exercise of `shadelab exercise`: its stub in the editor, and the same
sampled-input check as `shadelab exercise check` run in the page (WebGL2 transform feedback on the
harness), judged by the rule of shadelab.teach.judging on the data shadelab.teach.lessons writes out.

A click on the canvas inspects that pixel: N, L, V, H and R drawn as arrows over the picture and
the terms of I beside it, re-computed in the page in float32 from the frame the draws used (the
triangle under the pixel and its perspective-correct weights; Gouraud: the three vertex intensities
mixed; Phong: the interpolated normal before and after normalisation).

`bare=1` shows the canvas alone at the top left, W x H CSS pixels, for tests. `--measure` opens
the page in headless Chromium (SwiftShader) for each request of DRIFT_REQUESTS, compares the canvas
with `shadelab render` of the same request and records the figures in reference_images/manifest.json
under its own top-level key, "playground_drift".
"""

from __future__ import annotations

import dataclasses
import datetime
import itertools
import json
import re
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import urlencode

import numpy as np
from markupsafe import Markup

from shadelab import shaders, templates
from shadelab.errors import UsageError
from shadelab.teach.catalogue import EXERCISES
from shadelab.teach.lessons import lesson_data
from shadelab.teach.stubs import FUNCTION_HEADER, stub, untouched

if TYPE_CHECKING:
    import argparse

    from shadelab.scene import Scene

ASSETS = Path(__file__).resolve().parent / "playground"
# the page's script, one job a file, in the order of the data flow (one <script>: it works from file://)
JS_FILES = ("prelude.js", "glsl.js", "glmath.js", "geometry.js", "frame.js", "uniforms.js", "renderer.js", "state.js",
            "lighting.js", "inspector.js", "format.js", "stubs.js", "lessons.js", "errors.js", "readout.js", "link.js",
            "app.js", "main.js")
MANIFEST_KEY = "playground_drift"
BAR = {"within2": 0.995}         # the page agrees with shadelab render on 99.5% of pixels within 2/255
# the one console message a page may cause: ANGLE's performance note when the canvas is read back
# (the views, or the screenshot); anything else at warning level or above counts
HARMLESS = re.compile(r"GL Driver Message \(OpenGL, Performance, .*\): GPU stall due to ReadPixels")


def glsl_files() -> dict[str, str]:
    root = shaders.glsl_dir()
    return {p.relative_to(root).as_posix(): p.read_text()
            for p in sorted(root.rglob("*")) if p.suffix in (".glsl", ".vert", ".frag")}




def lessons() -> dict:
    """Every exercise's lesson_data (the checker's own samples, expected values, tolerance and
    mistake models, written out of shadelab.teach.lessons), in the chapter's order (its sections,
    then the shadow demo), each with the first request `shadelab exercise check` renders it with
    (the scene a lesson opens on)."""

    def order(name: str) -> tuple:
        """The chapter's sections in order, then an exercise of the whole chapter (equation "5": the
        shadow demo), as the atlas orders its parts (atlas.modes.CHAPTERS)."""
        section = tuple(int(x) for x in EXERCISES[name].equation.split("."))
        return (len(section) == 1, section)

    out = {}
    for name in sorted(EXERCISES, key=order):     # a stable sort: the menu keeps EXERCISES' order within 5.2
        scene, overrides = EXERCISES[name].renders[0]
        view = {k: v for k, v in overrides.items() if k in ("shading", "specular_model")}
        out[name] = {**lesson_data(name), "opens": {"scene": scene, **view},
                     # the functions check's note watches (stubs.untouched): all of them in the stub
                     "stub_functions": untouched(EXERCISES[name], stub(EXERCISES[name]))}
    return out


# the Scene fields the page's controls set that shadelab render's rule (request.warnings.flag_findings)
# may find a given flag changes nothing for; the marker's rule asks where the light is (frame.js
# markerInView, the twin of request.warnings.marker_in_view)
RULED_FIELDS = ("light_position", "shininess", "specular", "specular_model", "attenuation", "shading")


def unchanging_flags() -> dict[str, dict[str, list[str]]]:
    """{scene: {"LSP": [field, ...]}}: for each built-in scene with lighting L, the Especular box S
    and a positional light P (each 1 or 0), the RULED_FIELDS whose flag changes nothing by shadelab
    render's own rule, so that the page's "same picture" line leaves them out. Among the page's
    controls the rule turns on these three alone (the marker apart)."""
    from shadelab.request.warnings import flag_findings
    from shadelab.scene import BUILTIN, load_scene, with_overrides

    out = {}
    for name in BUILTIN:
        out[name] = {}
        scene = load_scene(name)
        for lighting, specular, positional in itertools.product((True, False), repeat=3):
            light = (*scene.light_position[:3], 1.0 if positional else 0.0)
            s = with_overrides(scene, lighting=lighting, specular=specular, light_position=light)
            key = f"{int(lighting)}{int(specular)}{int(positional)}"
            out[name][key] = [f for f in RULED_FIELDS if flag_findings(s, {f})]
    return out


def page_data() -> dict:
    from shadelab.maths import geometry
    from shadelab.scene import BUILTIN, load_scene

    return {
        "unchanging_flags": unchanging_flags(),
        "programs": shaders.PROGRAMS,
        "dialects": shaders.DIALECTS,
        "scenes": {name: dataclasses.asdict(load_scene(name)) for name in BUILTIN},
        "axes_lines": [x for v in geometry.AXIS_LINES for x in v],
        "arrowheads": [x for v in geometry.ARROWHEADS for x in v],
        "lessons": lessons(),
        "function_header": FUNCTION_HEADER.pattern,
    }


def build_html() -> str:
    """The whole page as one string (templates/playground.html). The page's own files go in as
    they are (Markup): CSS and JS inside <style> and <script>, and each glsl/ file verbatim in a
    script element of its own, which no file may end early."""
    glsl = []
    for path, text in glsl_files().items():
        if "</script" in text.lower():
            raise ValueError(f"glsl/{path} holds '</script', which would end its <script> element")
        glsl.append((path, Markup(text)))
    data = json.dumps(page_data(), separators=(",", ":")).replace("</", "<\\/")
    return templates.render("playground.html", css=Markup((ASSETS / "playground.css").read_text()),
                            data=Markup(data), glsl=glsl,
                            js=Markup("\n".join((ASSETS / name).read_text() for name in JS_FILES)))


def write(path: str | Path) -> Path:
    from shadelab.output import files
    path = Path(path)
    files.write_text(path, build_html())
    return path


# ------------------------------------------------------------------ the page against shadelab render

def number_text(v) -> str:
    """The shortest text that reads back as the same float (JavaScript's Number() included)."""
    short = f"{float(v):g}"
    return short if float(short) == float(v) else repr(float(v))


def query(scene: Scene, bare: bool = True) -> str:
    """The playground's URL query for a Scene (the same request as `shadelab render`)."""
    q = {"scene": scene.name, "size": f"{scene.width}x{scene.height}", "shading": scene.shading,
         "specular_model": scene.specular_model, "light": ",".join(number_text(v) for v in scene.light_position),
         "brillo": number_text(scene.shininess), "especular": int(scene.specular), "lighting": int(scene.lighting),
         "angle": number_text(scene.angle), "tessellation": f"{scene.slices}x{scene.stacks}", "axes": int(scene.axes),
         "marker": int(scene.marker), "attenuation": ",".join(number_text(v) for v in scene.attenuation)}
    if bare:
        q["bare"] = 1
    return "?" + urlencode(q)


WAIT_READY = ("new Promise((ok, fail) => { const t0 = Date.now(); (function poll() {"
              " if (document.body.dataset.ready === 'yes') ok(true);"
              " else if (Date.now() - t0 > 20000) fail(new Error('the playground did not get ready'));"
              " else setTimeout(poll, 10); })(); })")


def canvas_pixels(page_url: str, scene: Scene, browser, profile: str = "plain") -> tuple[np.ndarray, list]:
    """(H, W, 3) uint8 screenshot of the bare canvas for the request, and the page's console."""
    from shadelab.teach.browser import png_pixels

    url = page_url + query(scene) + ("" if profile == "plain" else f"&profile={profile}")
    page = browser.open(url, scene.width, scene.height)
    try:
        page.evaluate(WAIT_READY)
        px = png_pixels(page.screenshot(scene.width, scene.height))
        return px, page.console()
    finally:
        page.close()


def agreement_with_render(page_url: str, scene: Scene, browser, profile: str = "plain") -> dict:
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.qa.check import agreement

    shot, console = canvas_pixels(page_url, scene, browser, profile)
    render = get_backend("gl", "egl").render(build_frame(scene)).to_uint8()[..., :3]
    a = agreement(shot, render)
    errors = console_problems(console)
    return {**{k: a[k] for k in ("pixels", "within1", "within2", "max_diff", "max_at")},
            "over_2_steps": int(round((1 - a["within2"]) * a["pixels"])), "console": errors}


def console_problems(console: list) -> list[str]:
    return [f"{level}: {text}" for level, text in console
            if level in ("error", "exception") or (level == "warning" and not HARMLESS.search(text))]


# the requests measured by --measure: the chapter's scenes in each shading, and its toggles
DRIFT_REQUESTS = tuple(
    [(s, {"shading": sh}) for s in ("sphere", "shadow", "specular") for sh in ("gouraud", "phong", "flat")]
    + [("specular", {"specular": False}), ("shadow", {"angle": 30.0}),
       ("sphere", {"light_position": (-3.0, 4.0, 5.0, 1.0)}),
       ("specular", {"specular_model": "phong", "shading": "phong"}), ("sphere", {"lighting": False})])


def measure(size: tuple[int, int] = (512, 512), profiles: tuple[str, ...] = ("plain", "exact"), out=None) -> dict:
    from shadelab.qa.references import _cli_flags
    from shadelab.scene import load_scene, with_overrides
    from shadelab.teach.browser import Browser

    out = out or sys.stdout
    with tempfile.TemporaryDirectory() as d:
        page = write(Path(d) / "playground.html")
        rows = []
        with Browser() as b:
            for scene_name, overrides in DRIFT_REQUESTS:
                scene = with_overrides(load_scene(scene_name), width=size[0], height=size[1], axes=False,
                                       marker=False, **overrides)
                for profile in profiles:
                    r = agreement_with_render(page.as_uri(), scene, b, profile)
                    command = " ".join(["shadelab render", scene_name, *_cli_flags(overrides),
                                        f"--size {size[0]}x{size[1]}", "--no-axes --no-marker"])
                    rows.append({"command": command, "profile": profile, **r})
                    print(f"{command} [{profile}]: within 1/255 {r['within1']:.4%}, within 2/255 "
                          f"{r['within2']:.4%}, max {r['max_diff']}/255, {len(r['console'])} console errors",
                          file=out)
            version = b.version
    return {
        "source": "the playground (shadelab playground) in headless Chromium instead of shadelab render",
        "browser": version, "renderer": "ANGLE on SwiftShader (--enable-unsafe-swiftshader)",
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "bar": "at least 99.5% of pixels within 2/255, axes and marker off",
        "min_within1": min(r["within1"] for r in rows), "min_within2": min(r["within2"] for r in rows),
        "max_steps": max(r["max_diff"] for r in rows), "requests": rows,
    }


def record(result: dict) -> None:
    """Write the figures under their own top-level key of the references' manifest."""
    from shadelab.qa import manifest as MF
    manifest = MF.load_manifest()
    manifest[MANIFEST_KEY] = result
    MF.save_manifest(manifest)


# ------------------------------------------------------------------------ the command

def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("playground", help="write one self-contained WebGL2 page: the chapter's scenes and "
                                          "controls, Gouraud | Phong | difference, a chunk editor")
    p.add_argument("-o", "--output", default="playground.html", metavar="FILE.html",
                   help="the page to write (default playground.html)")
    p.add_argument("--measure", action="store_true",
                   help="compare the page in headless Chromium with shadelab render and print the figures; "
                        "writes no page and no file (exit 1 under the bar)")
    p.add_argument("--record", action="store_true",
                   help=f"with --measure: also record the figures in reference_images/manifest.json "
                        f"({MANIFEST_KEY}), the tracked file the browser tests read (a maintainer's step)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.measure:
        from shadelab.qa import manifest
        # refused before the measuring where there is no manifest to record the figures in
        manifest.reference_dir("playground --measure")
        result = measure()
        if args.record:
            record(result)
        print(f"{'recorded ' + MANIFEST_KEY if args.record else 'measured'}: min within 2/255 "
              f"{result['min_within2']:.4%}, max {result['max_steps']}/255")
        return 0 if result["min_within2"] >= BAR["within2"] else 1
    if not args.output.endswith((".html", ".htm")):
        raise UsageError(f"-o {args.output}: the playground is an .html file")
    print(write(args.output))
    return 0
