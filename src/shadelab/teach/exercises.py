"""shadelab exercise list | start NAME [DIR] | check NAME [DIR] [--json]: write the chapter's lighting yourself.

`start` writes DIR/NAME.glsl (DIR defaults to exercises/): the chunk glsl/chunks/NAME.glsl with
its function bodies replaced by a stub and a TODO giving the chapter's formula. `check` splices
the student's file in place of that chunk, then

1. compiles it on Mesa (GLSL 3.30) in the programs the check renders with, and as GLSL ES 3.00
   (WebGL2, glslangValidator) in every program that includes it: code either refuses fails, with
   the error in the student's own file and line;
2. runs the function for real on sampled inputs (glsl/harness/, transform feedback) against
   lighting.py and names the first failing input and, where the results equal one, the classic
   mistake (shadelab.teach.evaluate, whose lesson_data gives the same samples and rule to the
   playground); phong_shading, a whole stage move, is sampled per pixel on a coarse sphere
   against the NumPy rasterizer's per-fragment lighting;
3. renders the chapter's scenes with it against the references (reference_images/, or the gl
   backend's exact profile on the same context where the set has no such request) and writes
   DIR/NAME-report/report.html for the student (shadelab.teach.student_report): yours | the
   chapter's | |difference|, the failing inputs, the hint.

The student's file is read here and refused before anything runs (read_student: not a regular
file, over MAX_BYTES, not UTF-8, a #version or #extension line); the three steps run in a child
process (shadelab.teach.sandbox, check_job) under a time limit (--time-limit) and a memory limit
(--memory-limit): a check that passes one, or crashes the driver, is a FAIL that says which.

`--json` prints the verdict as data (check_result's docstring gives its keys). Exit 0 when
everything passes, 1 when something fails, 2 for bad input (an unknown exercise, a missing or
refused file).
A render passes at the project's bar for equal images: 99.9% of pixels within 1/255 and none
beyond 3/255 (the exact and plain profiles agree to that on these requests).
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab import shaders
from shadelab.errors import UsageError

if TYPE_CHECKING:
    import argparse

DEFAULT_DIR = "exercises"
RENDER_BAR = {"fail": 1.5 / 255, "failpercent": 0.1, "hardfail": 3.5 / 255}   # 99.9% within 1/255, max 3/255


@dataclass(frozen=True)
class Exercise:
    name: str                 # the chunk it replaces: glsl/chunks/NAME.glsl
    equation: str
    summary: str
    todo: dict                # function name -> what to compute (the chapter's formula)
    renders: tuple            # (scene, overrides): the requests it is rendered with
    formula: str = ""         # the formula to write, in text
    why: tuple = ()           # two lines: why the formula is what it is


EXERCISES = {e.name: e for e in (
    Exercise("lambert", "5.1.1", "Lambert's diffuse reflection, max(N.L, 0)",
             {"lambert": "5.1.1 Lambert's law, Id = Ii Kd (L.N): return the diffuse factor N.L for unit N and L, "
                         "and 0 where the light is behind the surface."},
             (("sphere", {"shading": "gouraud"}), ("shadow", {"shading": "gouraud"}),
              ("specular", {"shading": "phong"})),
             "max(N.L, 0)",
             ("A matte surface scatters light equally in every direction; the light it receives per unit area "
              "falls off as the cosine of the angle between N and L.",
              "Where the light is behind the surface (N.L < 0) it receives none: the term is 0, never negative.")),
    Exercise("distance_factor", "5.1.3", "the distance factor d = kc + kl dist + kq dist^2",
             {"distance_factor": "5.1.3 the distance factor, I = Ia Ka + Ii Kd (L.N) / d: return the divisor "
                                 "d = kc + kl dist + kq dist^2, with k = (kc, kl, kq)."},
             (("shadow", {"shading": "gouraud"}), ("shadow", {"attenuation": (1.0, 0.05, 0.01)}),
              ("sphere", {"attenuation": (0.5, 0.1, 0.02), "shading": "phong"})),
             "d = kc + kl dist + kq dist^2",
             ("A light further away lights less: the chapter divides the light's terms by a factor d that grows "
              "with the distance.",
              "d has a constant, a linear and a quadratic coefficient k = (kc, kl, kq); basic_lighting divides "
              "by it.")),
    Exercise("specular_blinn", "5.2", "Blinn's highlight (N.H)^n, H = (L + V) / |L + V|",
             {"specular_blinn": "5.2 Blinn's highlight (N.H)^n with the half vector H = (L + V) / |L + V|: 0 where "
                                "N.L <= 0 (the light behind the surface), and x^0 = 1 for n = 0."},
             (("specular", {"shading": "gouraud"}), ("specular", {"shading": "phong"}),
              ("specular", {"light_position": (-3.0, 4.0, 5.0, 1.0)})),
             "(N.H)^n with H = (L + V) / |L + V|; 0 where N.L <= 0; 1 for n = 0",
             ("A shiny surface reflects most light near the mirror direction; the half vector H lies halfway "
              "between L and V and equals N exactly there.",
              "(N.H)^n falls off from that direction faster the larger the shininess n; no light reaches a "
              "surface facing away from it.")),
    Exercise("specular_phong", "5.2", "Phong's highlight (R.V)^n, R = 2 (N.L) N - L",
             {"specular_phong": "5.2 Phong's highlight (R.V)^n with the reflection vector R = 2 (N.L) N - L: 0 where "
                                "N.L <= 0 (the light behind the surface), and x^0 = 1 for n = 0."},
             (("specular", {"shading": "gouraud", "specular_model": "phong"}),
              ("specular", {"shading": "phong", "specular_model": "phong"})),
             "(R.V)^n with R = 2 (N.L) N - L; 0 where N.L <= 0; 1 for n = 0",
             ("A shiny surface reflects most light along the mirror direction R of L about N; the eye sees the "
              "highlight when V is near R.",
              "(R.V)^n falls off from R faster the larger the shininess n; no light reaches a surface facing "
              "away from it.")),
    Exercise("basic_lighting", "5.2", "the whole model for light0: ambient + diffuse + specular, with d",
             {"light0_color": "5.2 the basic lighting model, I = Ke + Ka Ia_model + (Ka Ia + Kd Ii max(N.L, 0) "
                              "+ Ks Is highlight) / d, clamped to [0, 1], alpha Kd.a. L: the unit vector towards "
                              "light0.position (w = 0: a direction, d = 1); d = distance_factor(light0.k, dist) for a "
                              "positional light; V = normalize(-P) with local_viewer, else (0, 0, 1); "
                              "highlight = specular_phong(N, L, V, n) when specular_model == PHONG, "
                              "else specular_blinn."},
             (("sphere", {"shading": "gouraud"}), ("shadow", {"shading": "gouraud"}),
              ("specular", {"shading": "phong"}),
              ("specular", {"shading": "phong", "specular_model": "phong", "viewer": "local",
                            "attenuation": (1.0, 0.02, 0.01)})),
             "I = Ke + Ka Ia_model + (Ka Ia + Kd Ii max(N.L, 0) + Ks Is highlight) / d, clamped to [0, 1]",
             ("The light at a point is the sum of what every term reflects: the scene's ambient, the light's "
              "ambient, its diffuse and its specular parts.",
              "Only the light's own terms fade with distance (divided by d); the sum is clamped to [0, 1], as the "
              "frame buffer holds no more.")),
    Exercise("phong_shading", "5.4", "move the lighting from the vertex to the fragment shader (Gouraud -> Phong)",
             {}, (("sphere", {"shading": "phong"}), ("shadow", {"shading": "phong"}),
                  ("specular", {"shading": "phong"})),
             "light0_color(v_P, normalize(v_N)) in shade_fragment",
             ("Gouraud shading lights the vertices and interpolates colours, so a highlight between vertices is "
              "lost or smeared.",
              "Phong shading interpolates the normal and lights every fragment; the interpolated normal is "
              "shorter than 1, so normalize it.")),
)}

PHONG_TODO = """// TODO 5.4: this chunk still lights each vertex and interpolates the colour: Gouraud shading (5.3).
// Phong shading interpolates the normal instead and lights every fragment. Let shade_vertex pass the
// position and the normal on (out vec3 v_P, v_N) and let shade_fragment light the fragment with the
// interpolated normal made unit length again: light0_color(v_P, normalize(v_N))."""

_FUNCTION = re.compile(r"^(\w+)\s+(\w+)\s*\(([^)]*)\)\s*\{\s*$")
_STUB_RETURN = {"float": "return 0.0;", "vec3": "return vec3(0.0);", "vec4": "return vec4(0.0);", "void": ""}


def exercise(name: str) -> Exercise:
    if name not in EXERCISES:
        raise UsageError(f"no exercise {name!r} (shadelab exercise list: {', '.join(EXERCISES)})")
    return EXERCISES[name]


def stub(ex: Exercise) -> str:
    """The chunk with each function body replaced by a stub and its TODO."""
    glsl = shaders.glsl_dir()
    if ex.name == "phong_shading":
        header = [x for x in (glsl / "chunks" / "phong_shading.glsl").read_text().splitlines() if x.startswith("//")]
        body = [x for x in (glsl / "chunks" / "gouraud_shading.glsl").read_text().splitlines()
                if not x.startswith("//")]
        return "\n".join(header + PHONG_TODO.splitlines() + body) + "\n"
    out, skipping = [], False
    for line in (glsl / "chunks" / f"{ex.name}.glsl").read_text().splitlines():
        m = _FUNCTION.match(line)
        if m and m.group(2) in ex.todo:
            out.append(line)
            out += textwrap.wrap(f"TODO {ex.todo[m.group(2)]}", 96, initial_indent="    // ",
                                 subsequent_indent="    //      ")
            ret = _STUB_RETURN.get(m.group(1), "")
            if ret:
                out.append(f"    {ret}")
            skipping = True
            continue
        if skipping:
            if line.startswith("}"):
                skipping = False
                out.append(line)
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def programs_using(chunk_rel: str) -> list[str]:
    """The programs that name the chunk, debug programs aside (a student's own varyings need not
    match what those read)."""
    return [p for p in shaders.PROGRAMS if p not in shaders.DEBUG_PROGRAMS
            and any(chunk_rel in s.files for s in shaders.program_shaders(p, "330", "plain"))]


# ------------------------------------------------------------------ check

@dataclass
class Step:
    name: str
    passed: bool
    lines: list


MAX_BYTES = 1 << 20          # a student's file, hundreds of times the chapter's chunks
DEFAULT_TIME_LIMIT_S = 10.0  # ten times a normal check (docs/student-guide.md, Limits)
DIRECTIVES = ("version", "extension")   # the programs' preludes give these (glsl/preludes/); a chunk none
_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*(\w+)", re.M)
_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)


def read_student(ex: Exercise, folder: Path) -> tuple[Path, str]:
    """(path, text) of DIR/NAME.glsl, or UsageError before anything runs: not a regular file (a
    directory or FIFO: opened with O_NONBLOCK, so a FIFO with no writer cannot block), over
    MAX_BYTES, not UTF-8, a NUL byte, or a #version or #extension line."""
    path = folder / f"{ex.name}.glsl"
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise UsageError(f"{path} does not exist (shadelab exercise start {ex.name} {folder} writes it)") from None
    except OSError as e:
        raise UsageError(f"{path}: cannot read it ({e.strerror})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = "a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode) else \
                "not a regular file"
            raise UsageError(f"{path} is {kind}: the exercise is a GLSL text file")
        if st.st_size > MAX_BYTES:
            raise UsageError(f"{path} has {st.st_size} bytes: a student's file may have at most {MAX_BYTES} (1 MiB)")
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as e:
        raise UsageError(f"{path}: cannot read it ({e.strerror})") from None
    finally:
        os.close(fd)
    if len(data) > MAX_BYTES:
        raise UsageError(f"{path} has more than {MAX_BYTES} bytes: a student's file may have at most {MAX_BYTES} "
                         "(1 MiB)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise UsageError(f"{path}:{line}: not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start})") from None
    if "\0" in text:
        line = text.count("\n", 0, text.index("\0")) + 1
        raise UsageError(f"{path}:{line}: a NUL byte: a shader is text, and GL ends a string at its first NUL")
    refused = directive(text)
    if refused:
        line, name = refused
        raise UsageError(f"{path}:{line}: a #{name} line: the programs your file is spliced into give their own "
                         "#version (330 core, 300 es) and need no extension; remove it")
    return path, text


def directive(text: str) -> tuple[int, str] | None:
    """(line, name) of the first #version or #extension directive as GLSL's preprocessor finds it
    (GLSL ES 3.00 3.1-3.4): lines spliced at a backslash-newline first, then comments blanked
    (to spaces of the same length, so positions keep their lines)."""
    import bisect
    import itertools

    pieces = text.replace("\r\n", "\n").replace("\r", "\n").split("\\\n")
    joined = "".join(pieces)
    spliced = list(itertools.accumulate(len(x) for x in pieces[:-1]))   # where a newline was removed
    plain = _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), joined)
    for m in _DIRECTIVE.finditer(plain):
        if m.group(1) in DIRECTIVES:
            at = m.start(1)
            return plain.count("\n", 0, at) + bisect.bisect_right(spliced, at) + 1, m.group(1)
    return None


class ES300Validation:
    """glslangValidator (Khronos' reference front end) on the GLSL ES 3.00 text of each stage, in
    one run, started at once and read by `errors()`: it runs while Mesa compiles."""

    def __init__(self, stages: list[tuple[str, str, shaders.Shader]]):
        import shutil
        import subprocess
        import tempfile

        exe = shutil.which("glslangValidator")
        if not exe:
            raise UsageError("glslangValidator is missing: apt-get install glslang-tools")
        self.named, seen = {}, set()
        for label, stage, sh in stages:
            if sh.text not in seen:
                seen.add(sh.text)
                self.named[f"{len(self.named)}.{'vert' if stage == 'vertex' else 'frag'}"] = (label, sh)
        self.tmp = tempfile.TemporaryDirectory(prefix="shadelab-es300-")
        for fname, (_, sh) in self.named.items():
            Path(self.tmp.name, fname).write_text(sh.text)
        self.proc = subprocess.Popen([exe, *self.named], cwd=self.tmp.name, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True) if self.named else None

    def errors(self) -> list[str]:
        """The error lines, in the student's file and line (empty when every stage compiles)."""
        if self.proc is None:
            return []
        log, _ = self.proc.communicate()
        self.tmp.cleanup()
        if self.proc.returncode == 0:
            return []
        errors, current = [], None
        for line in log.splitlines():
            if line.strip() in self.named:
                current = self.named[line.strip()]
            elif current and line.startswith("ERROR: ") and "compilation terminated" not in line \
                    and "compilation errors" not in line and "No code generated" not in line:
                text = shaders.map_log(line[len("ERROR: "):].strip(), current[1])
                if text not in errors:
                    errors.append(text)
        return errors or [" ".join(log.split())[:300]]


def rendered_programs(ex: Exercise) -> list[str]:
    """The programs holding the student's chunk that the check renders with (the shading of each
    request), in order."""
    from shadelab.scene import load_scene

    using = programs_using(f"chunks/{ex.name}.glsl")
    shadings = dict.fromkeys(ov.get("shading") or load_scene(scene).shading for scene, ov in ex.renders)
    return [p for p in shadings if p in using]


def compile_step(ex: Exercise, overrides: dict, gl) -> Step:
    """The student's file compiled on Mesa (GLSL 3.30) in the programs the check renders with (and
    the harness, when its function runs), and as GLSL ES 3.00 (WebGL2) in every program that
    includes it: code that one of them refuses fails, the error at the student's line."""
    rel = f"chunks/{ex.name}.glsl"
    label = overrides[rel][0]
    stages = [(p, stage, sh) for p in programs_using(rel)
              for stage, sh in zip(shaders.STAGES, shaders.program_shaders(p, "es300", "plain", overrides))
              if label in sh.files]
    if ex.name in FUNCTION_EXERCISES:
        stages.append(("the sample harness", "vertex",
                       shaders.assemble(f"harness/{ex.name}.vert", "vertex", "es300", "plain", overrides)))
    es300 = ES300Validation(stages)
    programs = rendered_programs(ex)
    for p in programs:
        try:
            with gl.ctx:
                gl.program(p)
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
    return Step("compile", True, [f"compiles in {', '.join(programs)} (GLSL 3.30 on {renderer}) and in "
                                  f"{', '.join(es_programs)} as GLSL ES 3.00 (WebGL2)"])


FUNCTION_EXERCISES = ("lambert", "distance_factor", "specular_blinn", "specular_phong", "basic_lighting")


def _failing_rows(verdict, samples, got, expected, call, limit: int = 5) -> list[dict]:
    from shadelab.teach.evaluate import _num, close

    bad = np.flatnonzero(~close(got, expected))
    first = [int(bad[samples.category[bad] == c][0]) for c in dict.fromkeys(samples.category[bad])]  # one per class
    bad = sorted((first + [int(i) for i in bad if i not in first])[:limit])
    return [{"index": int(i), "category": str(samples.category[i]), "call": call(samples, i),
             "got": _num(got[i]), "expected": _num(expected[i])} for i in bad]


def samples_step(ex: Exercise, overrides: dict, gl, detail: dict | None = None) -> Step:
    """The function run on its sampled inputs; `detail`, when given, receives the verdict as data."""
    from shadelab.teach import evaluate

    if ex.name == "phong_shading":
        step = phong_shading_samples(overrides, gl)
        if detail is not None:
            detail.update({"passed": step.passed, "count": None, "failed": None, "first": None, "first_index": None,
                           "mistakes": [i for i, h in evaluate.PHONG_SHADING_MISTAKES
                                        if f"hint: {h}" in step.lines],
                           "hints": [x[len("hint: "):] for x in step.lines if x.startswith("hint: ")],
                           "failing": []})
        return step
    verdict, samples, got = evaluate.evaluate(ex.name, gl.ctx, overrides)
    if detail is not None:
        fn = evaluate.FUNCTIONS[ex.name]
        detail.update({"passed": verdict.passed, "count": verdict.count, "failed": verdict.failed,
                       "first": verdict.first or None, "first_index": verdict.first_index,
                       "mistakes": verdict.mistakes, "hints": verdict.hints,
                       "failing": [] if verdict.passed else
                       _failing_rows(verdict, samples, got, fn.expected(samples), fn.call)})
    if verdict.passed:
        return Step("samples", True, [f"{verdict.count} sampled inputs match lighting.py"])
    lines = [f"{verdict.failed} of {verdict.count} sampled inputs differ from lighting.py; the first: {verdict.first}"]
    lines += [f"hint: {h}" for h in verdict.hints]
    return Step("samples", False, lines)


PHONG_SAMPLE_REQUESTS = (("specular", {"shininess": 32.0}), ("sphere", {}))
# the mistakes of 5.4 run for real: (id in evaluate.PHONG_SHADING_MISTAKES, edits of the real chunk)
PHONG_SHADING_MODELS = (
    ("unnormalised_N", (("normalize(v_N)", "v_N"),)),
    ("object_space", (("v_P = P;", "v_P = in_P;"), ("v_N = N;", "v_N = in_N;"))),
)


def _twin(gl, profile: str, overrides: dict | None):
    """A gl backend of another profile or shader text on `gl`'s own context (one context per
    check): the programs, vertex arrays and uniform caches are its own, the framebuffers shared."""
    import copy
    import weakref

    twin = copy.copy(gl)
    twin.profile, twin.overrides = profile, overrides
    twin.programs, twin.uniforms = {}, {}
    twin.draw_uniforms, twin.buffers = weakref.WeakKeyDictionary(), weakref.WeakKeyDictionary()
    return twin


def phong_shading_samples(overrides: dict, gl) -> Step:
    """5.4 sampled per pixel: a coarse sphere (12 x 8) at 128 x 128, the student's phong program
    against the NumPy rasterizer, which lights every fragment with lighting.py. A mistake's hint is
    given when the student's pixels equal that mistake's (run for real) on every request."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides
    from shadelab.teach.evaluate import PHONG_SHADING_MISTAKES

    numpy_backend = get_backend("numpy", "egl")
    real = (shaders.glsl_dir() / "chunks" / "phong_shading.glsl").read_text()
    lines, frames, got = [], [], []
    for scene_name, extra in PHONG_SAMPLE_REQUESTS:
        scene = with_overrides(load_scene(scene_name), width=128, height=128, shading="phong", slices=12, stacks=8,
                               axes=False, marker=False, **extra)
        frame = build_frame(scene)
        frames.append((scene, frame))
        got.append(gl.render(frame).to_uint8()[..., :3])
        expected = numpy_backend.render(frame).to_uint8()[..., :3]
        a = _agreement(got[-1], expected)
        if _same(a):
            continue
        x, y = a["max_at"]
        command = (f"shadelab render {scene_name} --shading phong --tessellation 12x8 --size 128x128 --no-axes "
                   f"--no-marker" + (" --shininess 32" if extra else ""))
        lines.append(f"{scene_name}: {1 - a['within1']:.2%} of the pixels differ from lighting.py per fragment; the "
                     f"worst: pixel ({x}, {y}) of `{command}` gives {tuple(int(v) for v in got[-1][y, x])}, expected "
                     f"{tuple(int(v) for v in expected[y, x])}")
    if not lines:
        return Step("samples", True, ["per-fragment lighting matches lighting.py on every pixel of a coarse sphere "
                                      f"({len(PHONG_SAMPLE_REQUESTS)} requests)"])
    models, twins = {"per_vertex": lambda scene, frame: numpy_backend.render(
        build_frame(with_overrides(scene, shading="gouraud"))).to_uint8()[..., :3]}, []
    for mistake, edits in PHONG_SHADING_MODELS:
        wrong = real
        for old, new in edits:
            wrong = wrong.replace(old, new)
        twins.append(_twin(gl, "plain", {"chunks/phong_shading.glsl": (f"the {mistake} mistake", wrong)}))
        models[mistake] = lambda scene, frame, b=twins[-1]: b.render(frame).to_uint8()[..., :3]
    hints = dict(PHONG_SHADING_MISTAKES)
    try:
        for mistake, model in models.items():
            if all(_same(_agreement(g, model(scene, frame))) for g, (scene, frame) in zip(got, frames)):
                lines.append(f"hint: {hints[mistake]}")
    finally:
        for twin in twins:
            release(twin)
    return Step("samples", False, lines)


def _same(a: dict) -> bool:
    """Equal images at the project's bar: 99.9% of pixels within 1/255, none beyond 3/255."""
    return a["within1"] >= 0.999 and a["max_diff"] <= 3


def _reference(scene_name: str, overrides: dict) -> tuple[np.ndarray | None, str, str, Path | None]:
    """(pixels, where they come from, name, file) of the reference for a request: the reference
    set's image when it holds that request, else None (the caller renders the exact profile; so
    does an installed shadelab, which has no reference set)."""
    from shadelab.qa import references
    from shadelab.qa.check import read_rgb8
    from shadelab.qa.manifest import has_reference_set, reference_dir

    for r in references.reference_requests() if has_reference_set() else ():
        ov = {k: tuple(v) if isinstance(v, list) else v for k, v in r["overrides"].items()}
        if r["scene"] == scene_name and ov == overrides:
            path = reference_dir() / f"{r['name']}.png"
            if path.is_file():
                return read_rgb8(str(path)), f"reference_images/{r['name']}.png", r["name"], path
    return None, "the gl backend's exact profile, rendered now", "", None


def _agreement(a: np.ndarray, b: np.ndarray) -> dict:
    """shadelab.qa.check.agreement's figures of two (H, W, 3) uint8 images, without its histogram."""
    from shadelab.qa import pixeldiff

    d = pixeldiff.steps(a, b)
    most, at = pixeldiff.largest(d)
    return {"pixels": int(d.size), "within1": pixeldiff.share_within(d, 1), "within2": pixeldiff.share_within(d, 2),
            "max_diff": most, "max_at": list(at)}


def render_step(ex: Exercise, gl, report_dir: Path) -> tuple[Step, list]:
    """The chapter's scenes rendered with the student's file against the chapter's pictures (the
    reference set's, or the exact profile rendered now on the same context); judged at RENDER_BAR."""
    from concurrent.futures import ThreadPoolExecutor

    from shadelab.frame import build_frame
    from shadelab.output.files import AtomicOutput, write_bytes
    from shadelab.qa import pixeldiff
    from shadelab.qa.references import _cli_flags
    from shadelab.scene import load_scene, with_overrides

    rows, lines, ok, twin = [], [], True, None
    (report_dir / "images").mkdir(parents=True, exist_ok=True)
    writer = ThreadPoolExecutor(max_workers=1)       # the PNGs are written while the next request renders
    writes = []

    def write(rel: str, pixels: np.ndarray) -> None:
        writes.append(writer.submit(AtomicOutput(str(report_dir / rel)).commit, pixels))

    for scene_name, overrides in ex.renders:
        scene = with_overrides(load_scene(scene_name), **overrides)
        frame = build_frame(scene)
        new = gl.render(frame).to_uint8()[..., :3]
        ref, made, ref_name, ref_file = _reference(scene_name, overrides)
        if ref is None:
            twin = twin or _twin(gl, "exact", None)
            ref = twin.render(frame).to_uint8()[..., :3]
        flags = " ".join(_cli_flags(overrides))
        name = ref_name or f"{scene_name} {flags}".strip()
        slug = re.sub(r"[^\w.-]+", "-", name).strip("-")
        a = _agreement(new, ref)
        passed = bool(_same(a))
        files = {k: f"images/{slug}.{k}.png" for k in ("yours", "chapter", "difference")}
        write(files["yours"], new)
        if ref_file is not None:       # whole or not at all, as every file shadelab writes
            writes.append(writer.submit(write_bytes, report_dir / files["chapter"], ref_file.read_bytes()))
        else:
            write(files["chapter"], ref)
        if a["max_diff"]:
            write(files["difference"], pixeldiff.diff16(new, ref))
        else:                          # equal pixels: no black picture to write, the page says so
            files["difference"] = None
            (report_dir / f"images/{slug}.difference.png").unlink(missing_ok=True)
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
        psnr = pixeldiff.psnr(new, ref)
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
    for w in writes:
        w.result()
    writer.shutdown()
    if twin is not None:
        release(twin)
    return Step("renders", ok, lines), rows


_BODY = re.compile(r"^(\w+)\s+(\w+)\s*\([^)]*\)\s*\{\s*$")


def _bodies(text: str) -> dict:
    """function name -> its body without comments and blank space (a top-level `}` ends it)."""
    out, current = {}, None
    for line in text.splitlines():
        m = _BODY.match(line)
        if m:
            current = m.group(2)
            out[current] = ""
        elif current is not None:
            if line.startswith("}"):
                current = None
            else:
                out[current] += "".join(line.split("//")[0].split())
    return out


def untouched(ex: Exercise, text: str) -> list[str]:
    """The functions of the student's file whose body is still the stub's."""
    stubbed = _bodies(stub(ex))
    names = ex.todo or {"shade_fragment": ""}
    return [f for f, body in _bodies(text).items() if f in names and stubbed.get(f) == body]


CHECK_JOB = "shadelab.teach.exercises:check_job"
OPEN_CONTEXT = "shadelab.teach.exercises:open_context"


def check_result(name: str, folder: str | Path = DEFAULT_DIR, platform: str = "egl",
                 time_limit: float = DEFAULT_TIME_LIMIT_S, memory_limit: int | None = None, worker=None) -> dict:
    """Check the student's DIR/NAME.glsl in a child process under a time and a memory limit
    (shadelab.teach.sandbox; `worker`, a sandbox.Worker, is used and kept when given, with its own
    memory limit); the file is read and refused here, before anything runs. The verdict as data:

        {exercise, section, formula, file, passed, report,
         steps: [{name: compile|samples|renders, passed, lines: [text]}],
         samples: {passed, count, failed, first, first_index, mistakes: [ids], hints: [text],
                   failing: [{index, category, call, got, expected}]} or null (no compile),
         renders: [{name, passed, within1, max_diff, command}],
         limit: null, or {kind: time|memory|crash, seconds, megabytes, signal, step, line}: the
                check was stopped (its one step: the step it was in, its line the limit's)}
    """
    from shadelab.teach import sandbox

    ex = exercise(name)
    folder = Path(folder)
    path, text = read_student(ex, folder)
    job = {"name": ex.name, "folder": str(folder), "platform": platform, "path": str(path), "text": text}
    if worker is None:
        limit = sandbox.DEFAULT_MEMORY_MB if memory_limit is None else memory_limit
        with sandbox.Worker(limit, OPEN_CONTEXT, {"platform": platform}) as w:
            outcome = w.run(CHECK_JOB, job, time_limit)
    else:
        outcome = worker.run(CHECK_JOB, job, time_limit)
    if outcome.status == "ok":
        if outcome.stderr:          # what Mesa's loader said (glprobe replays it), as a check in process would
            sys.stderr.write(outcome.stderr)
        return outcome.value
    if outcome.status == "error":
        raise UsageError(outcome.error)
    return stopped_result(ex, path, folder, outcome)


def stopped_result(ex: Exercise, path: Path, folder: Path, outcome) -> dict:
    """The FAIL of a check a limit stopped (a sandbox.Outcome), with its report page."""
    from shadelab.teach import student_report

    report_dir = folder / f"{ex.name}-report"
    _remove_dead_temporaries(report_dir, report_dir / "images")
    done = outcome.done or {}
    steps = done.get("steps", []) + [{"name": outcome.step or "compile", "passed": False, "lines": [outcome.line]}]
    result = {"exercise": ex.name, "section": ex.equation, "formula": ex.formula, "file": str(path),
              "passed": False, "steps": steps, "samples": done.get("samples"), "renders": [], "limit": outcome.limit}
    result["report"] = str(student_report.write(result, [], report_dir))
    return result


def _remove_dead_temporaries(*folders: Path) -> None:
    """The temporaries the killed child was writing: files.remove_stale removes them once they are
    STALE_AFTER_S old (younger, one could be a live writer's between its creation and its flock),
    so a young one is waited for."""
    import time

    from shadelab.output import files

    young = []
    for d in folders:
        with contextlib.suppress(OSError):
            young += [e.stat().st_mtime for e in os.scandir(d) if files.is_temporary_name(e.name)]
    if young:
        time.sleep(max(0.0, max(young) + files.STALE_AFTER_S - time.time()))
    for d in folders:
        files.remove_stale(d)


# ------------------------------------------------------------------ in the sandbox's child

_contexts: dict = {}      # platform -> a plain GLBackend: this process's one GL context


def open_context(platform: str = "egl"):
    """The process's GL context for `platform` (made once; a worker's setup makes it)."""
    from shadelab.backends.gl import GLBackend

    if platform not in _contexts:
        _contexts[platform] = GLBackend(platform, profile="plain")
    return _contexts[platform]


def release(backend) -> None:
    """Release the GL objects a _twin made (programs, vertex arrays, buffers); the framebuffers
    are its context's, kept. moderngl frees nothing by itself (Context.gc_mode None)."""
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


def check_job(name: str, folder: str, platform: str, path: str, text: str) -> dict:
    """Compile, sample and render the student's text on this process's context; write the report;
    the verdict as check_result gives it."""
    from shadelab.teach import sandbox, student_report

    ex = exercise(name)
    folder = Path(folder)
    overrides = {f"chunks/{ex.name}.glsl": (path, text)}
    gl = _twin(open_context(platform), "plain", overrides)
    report_dir = folder / f"{ex.name}-report"
    steps, rows, detail = [], [], None
    try:
        sandbox.progress("compile")
        steps.append(compile_step(ex, overrides, gl))
        if steps[0].passed:
            detail = {}
            sandbox.progress("samples", steps=_step_data(steps))
            steps.append(samples_step(ex, overrides, gl, detail))
            sandbox.progress("renders", steps=_step_data(steps), samples=detail)
            render, rows = render_step(ex, gl, report_dir)
            steps.append(render)
    finally:
        release(gl)
    passed = all(s.passed for s in steps)
    stubbed = untouched(ex, text)
    if stubbed and not passed:
        steps[-1].lines.append(f"note: {', '.join(stubbed)} in {Path(path).name} is still the stub: fill in its TODO")
    result = {"exercise": ex.name, "section": ex.equation, "formula": ex.formula, "file": path,
              "passed": passed, "steps": _step_data(steps), "samples": detail,
              "renders": [{k: r[k] for k in ("name", "passed", "within1", "max_diff", "command")} for r in rows],
              "limit": None}
    sandbox.progress("report", steps=result["steps"], samples=detail)
    result["report"] = str(student_report.write(result, rows, report_dir))
    return result


def _step_data(steps: list) -> list:
    return [{"name": s.name, "passed": s.passed, "lines": _bounded(s.lines)} for s in steps]


def _bounded(lines: list, count: int = 12, width: int = 600) -> list:
    """At most `count` lines of at most `width` characters: a compiler's log of a hostile file is long."""
    out = [x if len(x) <= width else x[:width] + " ..." for x in lines[:count]]
    return out + ([f"... and {len(lines) - count} more lines"] if len(lines) > count else [])


def check(name: str, folder: str | Path = DEFAULT_DIR, platform: str = "egl", out=None,
          as_json: bool = False, time_limit: float = DEFAULT_TIME_LIMIT_S, memory_limit: int | None = None) -> int:
    out = out or sys.stdout
    result = check_result(name, folder, platform, time_limit, memory_limit)
    if as_json:
        import json
        print(json.dumps(result, indent=1), file=out)
        return 0 if result["passed"] else 1
    ex = exercise(name)
    print(f"exercise {ex.name} ({ex.equation}, {ex.summary}): {result['file']}", file=out)
    for s in result["steps"]:
        print(f"{s['name']}: {'ok' if s['passed'] else 'FAIL'}", file=out)
        for line in s["lines"]:
            print(f"  {line}", file=out)
    print(f"report: {result['report']}", file=out)
    print("PASS" if result["passed"] else "FAIL", file=out)
    return 0 if result["passed"] else 1


# ------------------------------------------------------------------------ the command

def add_parser(sub: argparse._SubParsersAction) -> None:
    e = sub.add_parser("exercise", help="write the chapter's lighting yourself: list, start NAME, check NAME")
    verbs = e.add_subparsers(dest="verb", required=True, parser_class=type(e))
    verbs.add_parser("list", help="the exercises")
    for verb, what in (("start", "write DIR/NAME.glsl: the chunk with a stub and a TODO"),
                       ("check", "compile, sample, render and report DIR/NAME.glsl")):
        v = verbs.add_parser(verb, help=what)
        v.add_argument("name", metavar="NAME", help=", ".join(EXERCISES))
        v.add_argument("dir", nargs="?", default=DEFAULT_DIR, metavar="DIR", help=f"default {DEFAULT_DIR}/")
        if verb == "start":
            v.add_argument("--force", action="store_true", help="overwrite DIR/NAME.glsl")
        else:
            v.add_argument("--platform", choices=["egl", "osmesa"], default="egl", help="the headless Mesa context")
            v.add_argument("--json", action="store_true", help="print the verdict as JSON (for the playground)")
            v.add_argument("--time-limit", type=_seconds, default=DEFAULT_TIME_LIMIT_S, metavar="S",
                           help=f"stop the check after S seconds: a FAIL (default {DEFAULT_TIME_LIMIT_S:g})")
            v.add_argument("--memory-limit", type=_megabytes, default=None, metavar="MB",
                           help="stop the check past MB megabytes of address space: a FAIL (default 4096; "
                                "llvmpipe reserves about 1100 of them)")
    e.set_defaults(run=run)


def _seconds(text: str) -> float:
    import argparse
    import math

    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and 0 < x <= 3600):
        raise argparse.ArgumentTypeError(f"--time-limit wants seconds, more than 0 and at most 3600, not {text!r}")
    return x


def _megabytes(text: str) -> int:
    import argparse

    if not text.isdigit() or not 256 <= int(text) <= 1 << 20:
        raise argparse.ArgumentTypeError(f"--memory-limit wants whole megabytes from 256 to {1 << 20}, not {text!r}")
    return int(text)


def run(args: argparse.Namespace) -> int:
    if args.verb == "list":
        for ex in EXERCISES.values():
            print(f"{ex.name:16s} {ex.equation:6s} {ex.summary}")
        return 0
    if args.verb == "start":
        from shadelab.output import files
        ex = exercise(args.name)
        path = Path(args.dir) / f"{ex.name}.glsl"
        if path.exists() and not args.force:
            raise UsageError(f"{path} exists: it may hold your work (--force overwrites it)")
        path.parent.mkdir(parents=True, exist_ok=True)
        files.write_text(path, stub(ex))
        print(f"{path}: fill in the TODO, then: shadelab exercise check {ex.name}"
              + ("" if args.dir == DEFAULT_DIR else f" {args.dir}"))
        return 0
    return check(args.name, args.dir, args.platform, as_json=args.json, time_limit=args.time_limit,
                 memory_limit=args.memory_limit)
