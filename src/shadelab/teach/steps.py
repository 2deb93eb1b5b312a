"""The three steps of `shadelab exercise check`, on one GL context: compile, samples, renders.

1. compile: the student's chunk compiled on Mesa (GLSL 3.30) in the programs the check renders
   with, and as GLSL ES 3.00 (WebGL2, shadelab.teach.glslang) in every program that includes it;
2. samples: the function run for real on its sampled inputs (shadelab.teach.harness) and judged
   by the one rule (shadelab.teach.judging) against lighting.py's values and the classic
   mistakes' models (shadelab.teach.samples); a stage, gouraud_shading or phong_shading, per
   pixel on a coarse sphere against the NumPy rasterizer's (samples.STAGES);
3. renders: the chapter's scenes rendered with it against the chapter's pictures (the reference
   set's, or the gl backend's exact profile on the same context), at the project's bar for equal
   images, 99.9% of pixels within 1/255 and none beyond 3/255; shadow_matrix's draw the shadow
   with the matrix the student's function gives for the scene's plane and light.
"""

from __future__ import annotations

import collections
import contextlib
import copy
import dataclasses
import functools
import re
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shadelab import shaders
from shadelab.backends import get_backend
from shadelab.frame import Frame, build_frame
from shadelab.maths import glmath
from shadelab.output.files import AtomicOutput, write_bytes
from shadelab.qa import pixeldiff, references
from shadelab.qa.check import read_rgb8
from shadelab.qa.manifest import has_reference_set, reference_dir
from shadelab.qa.references import _cli_flags
from shadelab.scene import Scene, load_scene, with_overrides
from shadelab.teach import judging
from shadelab.teach.catalogue import Exercise
from shadelab.teach.glslang import ES300Validation
from shadelab.teach.harness import harness_program, run_harness
from shadelab.teach.samples import (
    FUNCTIONS,
    STAGES,
    ExerciseSamples,
    Samples,
    Stage,
    number_text,
)


@dataclass
class Step:
    name: str
    passed: bool
    lines: list


# ------------------------------------------------------------------ 1. compile

@functools.cache
def _chapter_sources(dialect: str, profile: str) -> dict:
    """{glsl path: (label, text)}: shaders.resolve's answer for every path under glsl/ (a layer's
    file also under its path without the layer), read once per process."""
    root = shaders.glsl_dir()
    rels = set()
    for p in root.rglob("*"):
        if p.is_file():
            rel = p.relative_to(root).as_posix()
            head, _, rest = rel.partition("/")
            rels.update([rel, rest] if head in (shaders.EXACT_DIR, *shaders.DIALECTS) and rest else [rel])
    out = {}
    for rel in sorted(rels):
        with contextlib.suppress(FileNotFoundError):     # a layer's own file, not there in this one
            found = shaders.resolve(rel, dialect, profile, None, root)
            if found is not None:
                out[rel] = found
    return out


def with_chapter(overrides: dict, dialect: str = "330", profile: str = "plain") -> dict:
    """`overrides` over the chapter's own sources for that dialect and profile: the same shaders
    assembled (shaders.assemble), without reading glsl/ again for each submission."""
    return {**_chapter_sources(dialect, profile), **overrides}


@functools.cache
def programs_using(chunk_rel: str) -> tuple[str, ...]:
    """The programs that name the chunk, debug programs aside (a student's own varyings need not
    match what those read); the chapter's shaders, read once per process."""
    return tuple(p for p in shaders.PROGRAMS if p not in shaders.DEBUG_PROGRAMS
            and any(chunk_rel in s.files for s in shaders.program_shaders(p, "330", "plain")))


def rendered_programs(ex: Exercise) -> list[str]:
    """The programs holding the student's chunk that the check renders with (the shading of each
    request), in order."""
    using = programs_using(f"chunks/{ex.name}.glsl")
    shadings = dict.fromkeys(ov.get("shading") or _scene(scene, ()).shading for scene, ov in ex.renders)
    return [p for p in shadings if p in using]


def compile_step(ex: Exercise, overrides: dict, gl) -> Step:
    """The student's file compiled on Mesa (GLSL 3.30) in the programs the check renders with (and
    the harness, when its function runs), and as GLSL ES 3.00 (WebGL2) in every program that
    includes it: code that one of them refuses fails, the error at the student's line."""
    rel = f"chunks/{ex.name}.glsl"
    label = overrides[rel][0]
    es = with_chapter(overrides, "es300", "plain")
    stages = [(p, stage, sh) for p in programs_using(rel)
              for stage, sh in zip(shaders.STAGES, shaders.program_shaders(p, "es300", "plain", es))
              if label in sh.files]
    if ex.name in FUNCTIONS:
        stages.append(("the sample harness", "vertex",
                       shaders.assemble(f"harness/{ex.name}.vert", "vertex", "es300", "plain", es)))
    es300 = ES300Validation(stages)
    programs = rendered_programs(ex)
    try:
        for p in programs:
            with gl.ctx:
                gl.program(p)
        if not programs:               # a function no program includes (shadow_matrix): its harness
            harness_program(gl.ctx, ex.name, with_chapter(overrides)).release()
    except shaders.ShaderError as e:
        es300.errors()
        return Step("compile", False, [str(e)])
    errors = es300.errors()
    if errors:
        return Step("compile", False, ["compiles as GLSL 3.30 (desktop GL) but not as GLSL ES 3.00, which WebGL2 "
                                       "and the playground run (GLSL ES converts no int to a float: 0.0, not 0):"]
                    + errors[:4])
    with gl.ctx:
        renderer = gl.ctx.info["GL_RENDERER"]
    es_programs = list(dict.fromkeys(x[0] for x in stages))
    return Step("compile", True, [f"compiles in {', '.join(programs) or 'the sample harness'} (GLSL 3.30 on "
                                  f"{renderer}) and in {', '.join(es_programs)} as GLSL ES 3.00 (WebGL2)"])


# ------------------------------------------------------------------ 2. samples

def verdict(ex: ExerciseSamples, samples: Samples, got: np.ndarray) -> judging.Verdict:
    """judging.judge on the exercise's expected values and mistake models, with the words: the
    first failing input and each hinted mistake's hint."""
    v = judging.judge(got, ex.expected(samples),
                      [(m.id, None if m.model is None else m.model(samples),
                        None if m.model is not None else m.explains(samples)) for m in ex.mistakes])
    if not v.passed:
        i = v.first_index
        v.first = (f"{samples.category[i]} gives {number_text(got[i])}, expected "
                   f"{number_text(ex.expected(samples)[i])}: {ex.call(samples, i)}")
        hints = {m.id: m.hint for m in ex.mistakes}
        v.hints = [hints[m] for m in v.mistakes]
    return v


def sampled(name: str, ctx, overrides: dict) -> tuple[judging.Verdict, Samples, np.ndarray]:
    """Run the student's function (overrides in place of chunks/NAME.glsl) on its samples, judged."""
    ex = FUNCTIONS[name]
    samples = ex.make()
    got = run_harness(ctx, name, with_chapter(overrides), samples, ex.components)
    return verdict(ex, samples, got), samples, got


def _failing_rows(samples: Samples, got: np.ndarray, expected: np.ndarray, call, limit: int = 5) -> list[dict]:
    bad = np.flatnonzero(~judging.close(got, expected))
    first = [int(bad[samples.category[bad] == c][0]) for c in dict.fromkeys(samples.category[bad])]  # one per class
    bad = sorted((first + [int(i) for i in bad if i not in first])[:limit])
    return [{"index": int(i), "category": str(samples.category[i]), "call": call(samples, i),
             "got": number_text(got[i]), "expected": number_text(expected[i])} for i in bad]


def samples_step(ex: Exercise, overrides: dict, gl, detail: dict | None = None) -> Step:
    """The function run on its sampled inputs; `detail`, when given, receives the verdict as data."""
    if ex.name in STAGES:
        step = stage_samples(STAGES[ex.name], overrides, gl)
        if detail is not None:
            detail.update({"passed": step.passed, "count": None, "failed": None, "first": None, "first_index": None,
                           "mistakes": [i for i, h in STAGES[ex.name].mistakes
                                        if f"hint: {h}" in step.lines],
                           "hints": [x[len("hint: "):] for x in step.lines if x.startswith("hint: ")],
                           "failing": []})
        return step
    verdict, samples, got = sampled(ex.name, gl.ctx, overrides)
    if detail is not None:
        fn = FUNCTIONS[ex.name]
        detail.update({"passed": verdict.passed, "count": verdict.count, "failed": verdict.failed,
                       "first": verdict.first or None, "first_index": verdict.first_index,
                       "mistakes": verdict.mistakes, "hints": verdict.hints,
                       "failing": [] if verdict.passed else
                       _failing_rows(samples, got, fn.expected(samples), fn.call)})
    if verdict.passed:
        return Step("samples", True, [f"{verdict.count} sampled inputs match {FUNCTIONS[ex.name].source}"])
    lines = [f"{verdict.failed} of {verdict.count} sampled inputs differ from {FUNCTIONS[ex.name].source}; the first: "
             f"{verdict.first}"]
    lines += [f"hint: {h}" for h in verdict.hints]
    return Step("samples", False, lines)


def twin_backend(gl, profile: str, overrides: dict | None):
    """A gl backend of another profile or shader text on `gl`'s own context (one context per
    check): the programs, vertex arrays and uniform caches are its own, the framebuffers shared."""
    other = copy.copy(gl)
    other.profile, other.overrides = profile, overrides
    other.programs, other.uniforms = {}, {}
    other.draw_uniforms, other.buffers = weakref.WeakKeyDictionary(), weakref.WeakKeyDictionary()
    return other


def release(backend) -> None:
    """Release the GL objects a twin_backend made (programs, vertex arrays, buffers); the
    framebuffers are its context's, kept. moderngl frees nothing by itself (Context.gc_mode None)."""
    with backend.ctx:
        for entry in list(backend.buffers.values()):
            for x in (*entry["vaos"].values(), entry["P"], entry["N"], entry["indices"]):
                if x is not None:
                    x.release()
        for prog in backend.programs.values():
            prog.release()
    backend.buffers.clear()
    backend.programs.clear()
    backend.uniforms.clear()


@functools.cache
def _numpy_picture(scene_name: str, overrides: tuple) -> np.ndarray:
    """The NumPy rasterizer's picture of a stage's request (lighting.py at every fragment or at
    the vertices, as its shading says), rendered once per process."""
    pixels = get_backend("numpy", "egl").render(build_frame(_scene(scene_name, overrides))).to_uint8()[..., :3]
    pixels.flags.writeable = False
    return pixels


def stage_samples(stage: Stage, overrides: dict, gl) -> Step:
    """A stage (5.3, 5.4) sampled per pixel: a coarse sphere (12 x 8) at 128 x 128, the student's
    program against the NumPy rasterizer's, which lights with lighting.py. A mistake's hint is
    given when the student's pixels equal that mistake's on every request: the NumPy rasterizer's
    with the mistake's shading, or the real chunk with its edits, run for real."""
    real = (shaders.glsl_dir() / "chunks" / f"{stage.name}.glsl").read_text()
    keys = [_key({**stage.pixel_request, **extra}) for _, extra in stage.requests]
    lines, frames, got = [], [], []
    for (scene_name, extra), key in zip(stage.requests, keys):
        frame = build_frame(_scene(scene_name, key))
        frames.append(frame)
        got.append(gl.render(frame).to_uint8()[..., :3])
        expected = _numpy_picture(scene_name, key)
        a = _agreement(got[-1], expected)
        if _same(a):
            continue
        x, y = a["max_at"]
        command = (f"shadelab render {scene_name} --shading {stage.shading} --tessellation 12x8 --size 128x128 "
                   f"--no-axes --no-marker" + (" --shininess 32" if extra else ""))
        lines.append(f"{scene_name}: {1 - a['within1']:.2%} of the pixels differ from lighting.py "
                     f"{'per fragment' if stage.shading == 'phong' else 'per vertex, interpolated'}; the worst: "
                     f"pixel ({x}, {y}) of `{command}` gives {tuple(int(v) for v in got[-1][y, x])}, expected "
                     f"{tuple(int(v) for v in expected[y, x])}")
    if not lines:
        return Step("samples", True, [f"{stage.words} matches lighting.py on every pixel of a coarse sphere "
                                      f"({len(stage.requests)} requests)"])
    models, twins = {}, []
    for mistake, shading in stage.shadings:
        models[mistake] = lambda i, shading=shading: _numpy_picture(
            stage.requests[i][0], _key({**dict(keys[i]), "shading": shading}))
    for mistake, edits in stage.models:
        wrong = real
        for old, new in edits:
            wrong = wrong.replace(old, new)
        twins.append(twin_backend(gl, "plain", with_chapter({f"chunks/{stage.name}.glsl": (f"the {mistake} mistake",
                                                                                         wrong)})))
        models[mistake] = lambda i, b=twins[-1]: b.render(frames[i]).to_uint8()[..., :3]
    hints = dict(stage.mistakes)
    try:
        for mistake in hints:
            if mistake in models and all(_same(_agreement(g, models[mistake](i))) for i, g in enumerate(got)):
                lines.append(f"hint: {hints[mistake]}")
    finally:
        for twin in twins:
            release(twin)
    return Step("samples", False, lines)


def _same(a: dict) -> bool:
    """Equal images at the project's bar: 99.9% of pixels within 1/255, none beyond 3/255."""
    return a["within1"] >= 0.999 and a["max_diff"] <= 3


@functools.lru_cache(maxsize=64)
def _scene(scene_name: str, overrides: tuple) -> Scene:
    """A request's scene (a frozen Scene), parsed once per process; `overrides`: sorted (key, value) pairs."""
    return with_overrides(load_scene(scene_name), **dict(overrides))


def _key(overrides: dict) -> tuple:
    return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in overrides.items()))


@functools.lru_cache(maxsize=64)
def _reference_of(scene_name: str, overrides: tuple) -> tuple[np.ndarray | None, str, str, bytes | None]:
    ov = dict(overrides)
    for r in references.reference_requests() if has_reference_set() else ():
        if r["scene"] == scene_name and dict(_key(r["overrides"])) == ov:
            path = reference_dir() / f"{r['name']}.png"
            if path.is_file():
                data = path.read_bytes()
                pixels = read_rgb8(str(path))
                pixels.flags.writeable = False
                return pixels, f"reference_images/{r['name']}.png", r["name"], data
    return None, "the gl backend's exact profile, rendered now", "", None


def _reference(scene_name: str, overrides: dict) -> tuple[np.ndarray | None, str, str, bytes | None]:
    """(pixels, where they come from, name, the file's bytes) of the reference for a request: the
    reference set's image when it holds that request, else None (the caller renders the exact
    profile; so does an installed shadelab, which has no reference set). Read and decoded once
    per process: a worker keeps them across submissions."""
    return _reference_of(scene_name, _key(overrides))


_exact_pictures: collections.OrderedDict = collections.OrderedDict()   # (context, request) -> [pixels, PNG bytes]
EXACT_KEPT = 32


def _exact(gl, twin_box: list, scene_name: str, overrides: dict, frame) -> list:
    """[pixels, PNG bytes or None] of the exact profile's picture of a request on `gl`'s context,
    rendered on a twin (made in twin_box[0] when first needed) and kept for the process's later
    checks (the most recent EXACT_KEPT requests: a variant's are each student's own)."""
    key = (id(gl.ctx), scene_name, _key(overrides))
    if key in _exact_pictures:
        _exact_pictures.move_to_end(key)
        return _exact_pictures[key]
    if twin_box[0] is None:
        twin_box[0] = twin_backend(gl, "exact", None)
    pixels = twin_box[0].render(frame).to_uint8()[..., :3]
    pixels.flags.writeable = False
    _exact_pictures[key] = entry = [pixels, None]
    while len(_exact_pictures) > EXACT_KEPT:
        _exact_pictures.popitem(last=False)
    return entry


def _agreement(a: np.ndarray, b: np.ndarray) -> dict:
    """shadelab.qa.check.agreement's figures of two (H, W, 3) uint8 images, without its histogram."""
    d = pixeldiff.steps(a, b)
    most, at = pixeldiff.largest(d)
    return {"pixels": int(d.size), "within1": pixeldiff.share_within(d, 1), "within2": pixeldiff.share_within(d, 2),
            "max_diff": most, "max_at": list(at)}



# ------------------------------------------------------------------ 3. renders

# PNG at zlib level 1 with the Sub filter (OpenImageIO's png:compressionLevel and png:filter, libpng
# png.h PNG_FILTER_SUB): a report's pictures are written once and looked at once
PNG_FAST = {"png:compressionLevel": 1, "png:filter": 16}


def _encode(path: Path, pixels: np.ndarray) -> bytes:
    """Write `pixels` as the PNG `path` (whole or not at all, as every file shadelab writes); its bytes."""
    AtomicOutput(str(path)).commit(pixels, PNG_FAST)
    return path.read_bytes()


def _write_request(report_dir: Path, files: dict, new: np.ndarray, ref: np.ndarray, chapter: list,
                   equal: bool) -> None:
    """The request's three pictures: the chapter's (its file's bytes when it has them, else encoded
    once and kept in `chapter`), yours (the chapter's bytes when the pixels are equal) and the
    difference (when there is one)."""
    if chapter[1] is None:
        chapter[1] = _encode(report_dir / files["chapter"], ref)
    else:
        write_bytes(report_dir / files["chapter"], chapter[1])
    if equal:
        write_bytes(report_dir / files["yours"], chapter[1])
    else:
        _encode(report_dir / files["yours"], new)
    if files["difference"] is not None:
        _encode(report_dir / files["difference"], pixeldiff.diff16(new, ref))


def students_shadow(frame: Frame, scene: Scene, gl) -> Frame:
    """The frame with its shadow drawn through the student's shadow_matrix(plane, light), run on
    the GPU (the harness) for the scene's plane and light, in place of geometry.shadow_matrix's:
    modelview model M and projection model M, multiplied as frame.build_frame multiplies them."""
    s = Samples({"plane": np.array([scene.shadow_plane], np.float32),
                 "light": np.array([scene.light_position], np.float32)}, np.array(["the scene's"]))
    M = run_harness(gl.ctx, "shadow_matrix", gl.overrides, s, 16)[0].reshape(4, 4).T   # column after column
    draws = []
    for d in frame.draws:
        if d.program == "shadow":
            modelview = glmath.mul(d.shape.caster_modelview, M)
            d = dataclasses.replace(d, modelview=modelview, mvp=glmath.mul(frame.projection, modelview))
        draws.append(d)
    return dataclasses.replace(frame, draws=tuple(draws))


def render_step(ex: Exercise, gl, report_dir: Path, changes: dict | None = None) -> tuple[Step, list]:
    """The chapter's scenes rendered with the student's file against the chapter's pictures (the
    reference set's, or the exact profile rendered now on the same context); judged at RENDER_BAR.
    `changes` (a variant's light and material) are applied to every request; such a request has
    no reference image, so it is judged against the exact profile."""
    rows, lines, ok, twin = [], [], True, [None]
    (report_dir / "images").mkdir(parents=True, exist_ok=True)
    writer = ThreadPoolExecutor(max_workers=1)       # the PNGs are written while the next request renders
    writes = []
    for scene_name, request in ex.renders:
        overrides = {**request, **(changes or {})}
        scene = _scene(scene_name, _key(overrides))
        frame = build_frame(scene)
        new = gl.render(students_shadow(frame, scene, gl) if ex.name == "shadow_matrix" else frame)
        new = new.to_uint8()[..., :3]
        ref, made, ref_name, ref_bytes = _reference(scene_name, overrides)
        chapter = [ref, ref_bytes] if ref is not None else _exact(gl, twin, scene_name, overrides, frame)
        ref = chapter[0]
        flags = " ".join(_cli_flags(overrides))
        name = ref_name or f"{scene_name} {flags}".strip()
        slug = re.sub(r"[^\w.-]+", "-", name).strip("-")
        a = _agreement(new, ref)
        passed = bool(_same(a))
        files = {k: f"images/{slug}.{k}.png" for k in ("yours", "chapter", "difference")}
        if not a["max_diff"]:          # equal pixels: no black picture to write, the page says so
            files["difference"] = None
            (report_dir / f"images/{slug}.difference.png").unlink(missing_ok=True)
        writes.append(writer.submit(_write_request, report_dir, files, new, ref, chapter, not a["max_diff"]))
        x, y = a["max_at"]
        off = 1.0 - a["within1"]
        if passed:
            words = (f"Equal to the chapter's picture: {a['within1']:.2%} of the pixels within 1/255, the largest "
                     f"difference {a['max_diff']}/255.")
        else:
            words = (f"{off:.2%} of the pixels differ by more than 1/255 (the bar: 0.1%, and none by more than "
                     f"3/255); the largest difference is {a['max_diff']}/255, at pixel ({x}, {y}) from the top "
                     f"left: yours {tuple(int(v) for v in new[y, x])}, the chapter's "
                     f"{tuple(int(v) for v in ref[y, x])}.")
        psnr = pixeldiff.psnr(new, ref) if a["max_diff"] else None     # equal pixels: infinite
        figures = {"pixels": a["pixels"], "more than 1/255 off (nfail)": int(round(off * a["pixels"])),
                   "within 1/255": f"{a['within1']:.4%}", "within 2/255": f"{a['within2']:.4%}",
                   "largest difference": f"{a['max_diff']}/255 at ({x}, {y})",
                   "PSNR": "infinite (equal)" if psnr is None else f"{psnr:.2f} dB",
                   "the bar": "99.9% within 1/255, none beyond 3/255"}
        rows.append({"name": name, "passed": passed, "words": words, "figures": figures,
                     "command": f"shadelab render {scene_name} {flags}".strip(), "made": made,
                     "within1": a["within1"], "max_diff": a["max_diff"], **files})
        ok = ok and passed
        lines.append(f"{'pass' if passed else 'FAIL'} {name}: {a['within1']:.2%} of pixels within 1/255, max "
                     f"{a['max_diff']}/255")
    try:
        for w in writes:
            w.result()
    finally:
        writer.shutdown()
        if twin[0] is not None:
            release(twin[0])
    return Step("renders", ok, lines), rows
