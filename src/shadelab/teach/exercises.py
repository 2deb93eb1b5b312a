"""shadelab exercise list | start NAME [DIR] | check NAME [DIR]: write the chapter's lighting yourself.

`start` writes DIR/NAME.glsl (DIR defaults to exercises/): the chunk glsl/chunks/NAME.glsl with
its function bodies replaced by a stub and a TODO giving the chapter's formula. `check` splices
the student's file in place of that chunk, then

1. compiles every program that includes it on Mesa (errors in the student's own line numbers)
   and validates it as GLSL ES 3.00 (a warning where WebGL2 would refuse it);
2. runs the function for real on sampled inputs (glsl/harness/, transform feedback) against
   lighting.py and names the first failing input and, where the results match one, the classic
   mistake (shadelab.teach.evaluate); phong_shading, a whole stage move, is sampled per pixel
   on a coarse sphere against the NumPy rasterizer's per-fragment lighting;
3. renders the chapter's scenes with it against the references (reference_images/, or the gl
   backend's exact render where the set has no such request) and writes DIR/NAME-report/
   report.html with New | Reference | Diff x16 | FLIP.

Exit 0 when everything passes, 1 when something fails, 2 for bad input (an unknown exercise, a
missing file). A render passes at the project's bar for equal images: 99.9% of pixels within
1/255 and none beyond 3/255 (the exact and plain profiles agree to that on these requests).
"""

from __future__ import annotations

import re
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


EXERCISES = {e.name: e for e in (
    Exercise("lambert", "5.1.1", "Lambert's diffuse reflection, max(N.L, 0)",
             {"lambert": "5.1.1 Lambert's law, Id = Ii Kd (L.N): return the diffuse factor N.L for unit N and L, "
                         "and 0 where the light is behind the surface."},
             (("sphere", {"shading": "gouraud"}), ("shadow", {"shading": "gouraud"}),
              ("specular", {"shading": "phong"}))),
    Exercise("distance_factor", "5.1.3", "the distance factor d = 1 / (kc + kl dist + kq dist^2)",
             {"distance_factor": "5.1.3 the distance factor, I = Ia Ka + Id Kd (L.N) / d: return OpenGL's "
                                 "multiplier 1 / (kc + kl dist + kq dist^2), with k = (kc, kl, kq)."},
             (("shadow", {"shading": "gouraud"}), ("shadow", {"attenuation": (1.0, 0.05, 0.01)}),
              ("sphere", {"attenuation": (0.5, 0.1, 0.02), "shading": "phong"}))),
    Exercise("specular_blinn", "5.2", "Blinn's highlight (N.H)^n, H = (L + V) / |L + V|",
             {"specular_blinn": "5.2 Blinn's highlight (N.H)^n with the half vector H = (L + V) / |L + V|: 0 where "
                                "N.L <= 0 (the light behind the surface), and x^0 = 1 for n = 0."},
             (("specular", {"shading": "gouraud"}), ("specular", {"shading": "phong"}),
              ("specular", {"light_position": (-3.0, 4.0, 5.0, 1.0)}))),
    Exercise("specular_phong", "5.2", "Phong's highlight (R.V)^n, R = 2 (N.L) N - L",
             {"specular_phong": "5.2 Phong's highlight (R.V)^n with the reflection vector R = 2 (N.L) N - L: 0 where "
                                "N.L <= 0 (the light behind the surface), and x^0 = 1 for n = 0."},
             (("specular", {"shading": "gouraud", "specular_model": "phong"}),
              ("specular", {"shading": "phong", "specular_model": "phong"}))),
    Exercise("basic_lighting", "5.2", "the whole model for light0: ambient + diffuse + specular, with d",
             {"light0_color": "5.2 the basic lighting model, I = Ke + Ka Ia_model + d (Ka Ia + Kd Id max(N.L, 0) "
                              "+ Ks Is highlight), clamped to [0, 1], alpha Kd.a. L: the unit vector towards "
                              "light0.position (w = 0: a direction, no distance factor); d = distance_factor(light0.k, "
                              "dist) for a positional light; V = normalize(-P) with local_viewer, else (0, 0, 1); "
                              "highlight = specular_phong(N, L, V, n) when specular_model == 1, else specular_blinn."},
             (("sphere", {"shading": "gouraud"}), ("shadow", {"shading": "gouraud"}),
              ("specular", {"shading": "phong"}),
              ("specular", {"shading": "phong", "specular_model": "phong", "viewer": "local",
                            "attenuation": (1.0, 0.02, 0.01)}))),
    Exercise("phong_shading", "5.4", "move the lighting from the vertex to the fragment shader (Gouraud -> Phong)",
             {}, (("sphere", {"shading": "phong"}), ("shadow", {"shading": "phong"}),
                  ("specular", {"shading": "phong"}))),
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
    return [p for p in shaders.PROGRAMS
            if any(chunk_rel in s.files for s in shaders.program_shaders(p, "330", "plain"))]


# ------------------------------------------------------------------ check

@dataclass
class Step:
    name: str
    passed: bool
    lines: list


def _student(ex: Exercise, folder: Path) -> tuple[Path, dict]:
    path = folder / f"{ex.name}.glsl"
    if not path.is_file():
        raise UsageError(f"{path} does not exist (shadelab exercise start {ex.name} {folder} writes it)")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise UsageError(f"{path}: cannot read it ({e})") from None
    return path, {f"chunks/{ex.name}.glsl": (str(path), text)}


def compile_step(ex: Exercise, overrides: dict, gl) -> Step:
    from shadelab.teach.dialects import validate

    lines, ok = [], True
    rel = f"chunks/{ex.name}.glsl"
    programs = programs_using(rel)
    for p in programs:
        try:
            with gl.ctx:
                gl.program(p)
        except shaders.ShaderError as e:
            ok = False
            lines.append(str(e))
            break
    if ok:
        with gl.ctx:
            renderer = gl.ctx.info["GL_RENDERER"]
        warnings = []
        for p in programs:
            for stage, sh in zip(shaders.STAGES, shaders.program_shaders(p, "es300", "plain", overrides)):
                good, log = validate(sh, stage)
                if not good:
                    warnings.append(f"warning: as GLSL ES 3.00 (WebGL2) the {p} {stage} stage does not compile: "
                                    + "; ".join(x for x in log.splitlines() if "ERROR" in x)[:400])
        lines.append(f"compiles in {', '.join(programs)} (GLSL 3.30 on {renderer})"
                     + ("" if warnings else "; valid GLSL ES 3.00 too"))
        lines += warnings[:1]
    return Step("compile", ok, lines)


def samples_step(ex: Exercise, overrides: dict, gl) -> Step:
    from shadelab.teach import evaluate

    if ex.name == "phong_shading":
        return phong_shading_samples(overrides, gl)
    verdict, _, _ = evaluate.evaluate(ex.name, gl.ctx, overrides)
    if verdict.passed:
        return Step("samples", True, [f"{verdict.count} sampled inputs match lighting.py"])
    lines = [f"{verdict.failed} of {verdict.count} sampled inputs differ from lighting.py; the first: {verdict.first}"]
    lines += [f"hint: {h}" for h in verdict.hints]
    return Step("samples", False, lines)


PHONG_SAMPLE_REQUESTS = (("specular", {"shininess": 32.0}), ("sphere", {}))


def phong_shading_samples(overrides: dict, gl) -> Step:
    """5.4 sampled per pixel: a coarse sphere (12 x 8) at 128 x 128, the student's phong program
    against the NumPy rasterizer, which lights every fragment with lighting.py."""
    from shadelab.backends import get_backend
    from shadelab.backends.gl import GLBackend
    from shadelab.frame import build_frame
    from shadelab.qa.check import agreement
    from shadelab.scene import load_scene, with_overrides

    numpy_backend = get_backend("numpy", "egl")
    real = (shaders.glsl_dir() / "chunks" / "phong_shading.glsl").read_text()
    unnormalised = None               # the real chunk without normalize(v_N), run for real
    per_vertex = unit_length = True   # does every failing request match the mistake?
    lines, ok = [], True
    for scene_name, extra in PHONG_SAMPLE_REQUESTS:
        scene = with_overrides(load_scene(scene_name), width=128, height=128, shading="phong", slices=12, stacks=8,
                               axes=False, marker=False, **extra)
        frame = build_frame(scene)
        got = gl.render(frame).to_uint8()[..., :3]
        expected = numpy_backend.render(frame).to_uint8()[..., :3]
        if _same(agreement(got, expected)):
            continue
        ok = False
        a = agreement(got, expected)
        x, y = a["max_at"]
        command = (f"shadelab render {scene_name} --shading phong --tessellation 12x8 --size 128x128 --no-axes "
                   f"--no-marker" + (" --shininess 32" if extra else ""))
        lines.append(f"{scene_name}: {1 - a['within1']:.2%} of the pixels differ from lighting.py per fragment; the "
                     f"worst: pixel ({x}, {y}) of `{command}` gives {tuple(int(v) for v in got[y, x])}, expected "
                     f"{tuple(int(v) for v in expected[y, x])}")
        gouraud = numpy_backend.render(build_frame(with_overrides(scene, shading="gouraud"))).to_uint8()[..., :3]
        per_vertex = per_vertex and _same(agreement(got, gouraud))
        if unnormalised is None:
            wrong = real.replace("normalize(v_N)", "v_N")
            unnormalised = GLBackend(gl.platform, "plain", {"chunks/phong_shading.glsl": ("", wrong)})
        unit_length = unit_length and _same(agreement(got, unnormalised.render(frame).to_uint8()[..., :3]))
    if ok:
        return Step("samples", True, ["per-fragment lighting matches lighting.py on every pixel of a coarse sphere "
                                      f"({len(PHONG_SAMPLE_REQUESTS)} requests)"])
    if per_vertex:
        lines.append("hint: lighting per vertex where per fragment was asked: the pixels equal Gouraud shading "
                     "(5.3); move light0_color into shade_fragment and pass P and N on from shade_vertex")
    if unit_length:
        lines.append("hint: the interpolated normal is shorter than 1 between the vertices: normalize(v_N) "
                     "before lighting the fragment")
    return Step("samples", False, lines)


def _same(a: dict) -> bool:
    """Equal images at the project's bar: 99.9% of pixels within 1/255, none beyond 3/255."""
    return a["within1"] >= 0.999 and a["max_diff"] <= 3


def _reference(scene_name: str, overrides: dict) -> tuple[np.ndarray | None, str, str]:
    """(pixels, where they come from, name) of the reference for a request: the reference set's
    image when it holds that request, else None (the caller renders the exact profile)."""
    from shadelab.qa import references
    from shadelab.qa.check import read_rgb8
    from shadelab.qa.manifest import reference_dir

    for r in references.reference_requests():
        ov = {k: tuple(v) if isinstance(v, list) else v for k, v in r["overrides"].items()}
        if r["scene"] == scene_name and ov == overrides:
            path = reference_dir() / f"{r['name']}.png"
            if path.is_file():
                return read_rgb8(str(path)), f"reference_images/{r['name']}.png", r["name"]
    return None, "the gl backend's exact profile, rendered now", ""


def render_step(ex: Exercise, gl, report_dir: Path) -> tuple[Step, list]:
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.qa import compare as C
    from shadelab.qa.references import _cli_flags
    from shadelab.scene import load_scene, with_overrides

    rows, lines, ok = [], [], True
    (report_dir / "images").mkdir(parents=True, exist_ok=True)
    for scene_name, overrides in ex.renders:
        scene = with_overrides(load_scene(scene_name), **overrides)
        frame = build_frame(scene)
        new = gl.render(frame).to_uint8()[..., :3]
        ref, made, ref_name = _reference(scene_name, overrides)
        if ref is None:
            ref = get_backend("gl", gl.platform).render(frame).to_uint8()[..., :3]
        flags = " ".join(_cli_flags(overrides))
        name = ref_name or f"{scene_name} {flags}".strip()
        slug = re.sub(r"[^\w.-]+", "-", name).strip("-")
        A, B = C.buf_from_array(new), C.buf_from_array(ref)
        c = C.compare_bufs(A, B, C.Thresholds(**RENDER_BAR), "new", "reference")
        files = {k: f"images/{slug}.{k}.png" for k in ("new", "reference", "diff", "flip")}
        C.write_pixels(report_dir / files["new"], new)
        C.write_pixels(report_dir / files["reference"], ref)
        C.write_pixels(report_dir / files["diff"], C.diff_pixels(A, B))
        C.write_pixels(report_dir / files["flip"], C.flip_pixels(A, B))
        rows.append({"name": name, "verdict": "pass" if c.passed else "fail", "reason": c.summary(),
                     "command": f"shadelab render {scene_name} {flags}".strip(), "made": f"reference: {made}",
                     "figures": c.to_json(), **files})
        ok = ok and c.passed
        within1 = 1.0 - (c.nfail or 0) / max(c.npixels, 1)
        lines.append(f"{'pass' if c.passed else 'FAIL'} {name}: {within1:.2%} of pixels within 1/255, max "
                     f"{(c.maxerror or 0) * 255:.0f}/255, FLIP mean {c.flip_mean or 0:.4f}")
    return Step("renders", ok, lines), rows


def check(name: str, folder: str | Path = DEFAULT_DIR, platform: str = "egl", out=None) -> int:
    from shadelab.backends.gl import GLBackend
    from shadelab.qa import report

    out = out or sys.stdout
    ex = exercise(name)
    folder = Path(folder)
    path, overrides = _student(ex, folder)
    gl = GLBackend(platform, profile="plain", overrides=overrides)
    print(f"exercise {ex.name} ({ex.equation}, {ex.summary}): {path}", file=out)
    steps = [compile_step(ex, overrides, gl)]
    rows = []
    report_dir = folder / f"{ex.name}-report"
    if steps[0].passed:
        steps.append(samples_step(ex, overrides, gl))
        render, rows = render_step(ex, gl, report_dir)
        steps.append(render)
    passed = all(s.passed for s in steps)
    if "TODO" in path.read_text() and not passed:
        steps[-1].lines.append(f"note: {path.name} still holds its TODO")
    for s in steps:
        print(f"{s.name}: {'ok' if s.passed else 'FAIL'}", file=out)
        for line in s.lines:
            print(f"  {line}", file=out)
    intro = [f"{ex.name} ({ex.equation}): {path}"] + [f"{s.name}: {'ok' if s.passed else 'FAIL'}: {line}"
                                                       for s in steps for line in s.lines]
    page = report.write_report(rows, report_dir, title=f"shadelab exercise {ex.name}: "
                               f"{'pass' if passed else 'FAIL'}", intro=intro, backends_link=False)
    print(f"report: {page}", file=out)
    print("PASS" if passed else "FAIL", file=out)
    return 0 if passed else 1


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
    e.set_defaults(run=run)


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
    return check(args.name, args.dir, args.platform)
