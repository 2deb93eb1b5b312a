"""The mutation campaign's catalogue (shadelab.bench.mutation): each mutant one classic mistake
in the code that makes pixels, written as edits (path, the exact original snippet, its
replacement) so that it survives other changes to the file and fails loudly, by name, when its
snippet is no longer there exactly once. `equivalent` gives the reason in words for a mutant
expected to change no pixel of any request the project knows; the campaign checks it (the
renders byte for byte) rather than trusting it. `tests`: the test files most likely to kill it,
run first (pytest -x) when the reference images miss it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path


class MutantError(Exception):
    """A mutant whose snippet, or a function the operator mutants are made over, is not where the
    catalogue says."""


@dataclass(frozen=True)
class Mutant:
    name: str
    mistake: str                        # the mistake, in words
    area: str                           # glsl-exact, glsl-plain, programs, lighting, rasterizer, frame, ...
    edits: tuple                        # ((path, original, replacement), ...)
    tests: tuple = ()                   # likely killers, first
    equivalent: str = ""                # why it should change no pixel, if it should not
    generated: bool = False
    extra: dict = field(default_factory=dict)


EXACT_BL = "glsl/exact/chunks/basic_lighting.glsl"
PLAIN_BL = "glsl/chunks/basic_lighting.glsl"
TRANSFORM = "glsl/chunks/transform.glsl"
LIGHTING = "src/shadelab/maths/lighting.py"
TRIANGLES = "src/shadelab/rasterizer/triangles.py"
INTERP = "src/shadelab/rasterizer/interpolation.py"
FOPS = "src/shadelab/rasterizer/fragment_ops.py"
FRAME = "src/shadelab/frame.py"
GEOM = "src/shadelab/maths/geometry.py"
GL = "src/shadelab/backends/gl.py"
LEGACY = "src/shadelab/backends/legacy.py"

T_SHADERS = ("tests/test_shaders.py", "tests/test_lighting.py")
T_NUMPY = ("tests/test_rasterizer.py", "tests/test_numpy_backend.py", "tests/test_equivalence.py")
T_WITNESS = ("tests/test_witness_suite.py", "tests/test_equivalence.py", "tests/test_state.py")
T_GEOM = ("tests/test_geometry.py", "tests/test_shadow_matrix.py", "tests/test_equivalence.py")
T_SHADOW = ("tests/test_shadow_fixes.py", "tests/test_equivalence.py")
T_PLAIN = ("tests/test_teach_exercises.py", "tests/test_shaders.py", "tests/test_equivalence.py")
T_PY = ("tests/test_lighting.py", "tests/test_numpy_backend.py", "tests/test_equivalence.py")


def m(name, mistake, area, path, original, replacement, tests=(), equivalent="", more=()):
    return Mutant(name, mistake, area, ((path, original, replacement), *more), tuple(tests), equivalent)


HAND = [
    # ---- the GLSL chunks, both profiles (lambert.glsl and ambient.glsl are shared)
    m("lambert-abs", "abs(N.L): the dark side lit as if it faced the light", "glsl-both",
      "glsl/chunks/lambert.glsl", "return max(dot(N, L), 0.0);", "return abs(dot(N, L));", T_SHADERS),
    m("lambert-unclamped", "an unclamped N.L: negative diffuse subtracts the ambient on the dark side", "glsl-both",
      "glsl/chunks/lambert.glsl", "return max(dot(N, L), 0.0);", "return dot(N, L);", T_SHADERS),
    m("ambient-doubled", "Ka Ia taken twice (Ka Ia + Ia)", "glsl-both",
      "glsl/chunks/ambient.glsl", "return Ka * Ia;", "return Ka * Ia + Ia;", T_SHADERS),
    m("exact-reflect-L", "reflect(L, N) for Phong's R: the highlight on the wrong side", "glsl-exact",
      EXACT_BL, "vec3 R = reflect(-L, N);  // @eq 5.2.R\n    return dot(R, V);",
      "vec3 R = reflect(L, N);  // @eq 5.2.R\n    return dot(R, V);", T_SHADERS),
    m("plain-reflect-L", "reflect(L, N) for Phong's R (plain profile)", "glsl-plain",
      "glsl/chunks/specular_phong.glsl", "vec3 R = reflect(-L, N);", "vec3 R = reflect(L, N);", T_PLAIN),
    m("exact-unnormalised-H", "an unnormalised half vector H = L + V", "glsl-exact",
      EXACT_BL, "vec3 H = normalize(L + V);  // @eq 5.2.H\n    return dot(N, H);",
      "vec3 H = L + V;  // @eq 5.2.H\n    return dot(N, H);", T_SHADERS),
    m("plain-unnormalised-H", "an unnormalised half vector H = L + V (plain profile)", "glsl-plain",
      "glsl/chunks/specular_blinn.glsl", "vec3 H = normalize(L + V);", "vec3 H = L + V;", T_PLAIN),
    m("exact-half-exponent", "(N.H)^(n/2): the exponent halved", "glsl-exact",
      EXACT_BL, "highlight = cosine > 0.0 ? pow(cosine, n) : 0.0;",
      "highlight = cosine > 0.0 ? pow(cosine, n / 2.0) : 0.0;", T_SHADERS),
    m("plain-half-exponent", "(N.H)^(n/2) (plain profile)", "glsl-plain",
      "glsl/chunks/specular_blinn.glsl", "return n == 0.0 ? 1.0 : pow(NdotH, n);",
      "return n == 0.0 ? 1.0 : pow(NdotH, n / 2.0);", T_PLAIN),
    m("exact-distance-dropped", "the distance factor dropped (d = 1)", "glsl-exact",
      EXACT_BL, "d = mesa_distance_factor(light0.k, inv_dist);", "d = 1.0;", T_SHADERS),
    m("plain-distance-dropped", "the distance factor dropped (plain profile)", "glsl-plain",
      PLAIN_BL, "d = distance_factor(light0.k, length(VP));", "d = 1.0;", T_PLAIN),
    m("exact-distance-linear-only", "kq dist^2 taken as kq dist (the quadratic term's square lost)", "glsl-exact",
      EXACT_BL, "vec3(inv_dist * dist, dist, dist * dist)", "vec3(inv_dist * dist, dist, dist)", T_SHADERS),
    m("exact-scene-ambient-attenuated", "the scene's ambient Ka Ia_model attenuated by d", "glsl-exact",
      EXACT_BL, "vec3 I = ambient(Ka.rgb, Ia_model) + Ke;", "vec3 I = (1.0 / d) * ambient(Ka.rgb, Ia_model) + Ke;",
      T_SHADERS),
    m("exact-light-ambient-unattenuated", "the light's own ambient Ka Ia not attenuated", "glsl-exact",
      EXACT_BL, "I = lit.x * ambient(Ka.rgb, light0.Ia) + I;", "I = ambient(Ka.rgb, light0.Ia) + I;", T_SHADERS),
    m("exact-local-viewer-sign", "the local viewer's sign: V = normalize(P), away from the eye", "glsl-exact",
      EXACT_BL, "vec3 V = local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);\n",
      "vec3 V = local_viewer ? normalize(P) : vec3(0.0, 0.0, 1.0);\n", T_SHADERS),
    m("exact-highlight-dark-side", "a highlight on the dark side (the N.L > 0 test dropped)", "glsl-exact",
      EXACT_BL, "    if (NdotL > 0.0) {\n        if (n != 0.0) {", "    if (true) {\n        if (n != 0.0) {",
      T_SHADERS),
    m("exact-directional-L-unnormalised", "a directional light's L taken as its raw position", "glsl-exact",
      EXACT_BL, "L = light0_L;", "L = light0.position.xyz;", T_SHADERS),
    # both profiles' transform.glsl: the exact profile's object space (a directional light, the
    # infinite viewer, a modelview that keeps lengths) arrives as the identity normal_matrix
    m("exact-normal-matrix-as-modelview", "the normal matrix taken as the modelview's upper 3x3", "glsl-both",
      TRANSFORM, "    return normal_matrix * N;", "    return mat3(MV) * N;", T_SHADERS),
    m("exact-object-normal-eye-light", "the object-space normal used with an eye-space light", "glsl-both",
      TRANSFORM, "    return normal_matrix * N;", "    return N;", T_SHADERS),
    # ---- the programs and their varyings
    m("gouraud-varying-flat", "a Gouraud varying made flat: each triangle one colour", "programs",
      "glsl/chunks/gouraud_shading.glsl", "out vec4 v_color;            // the vertex's",
      "flat out vec4 v_color;            // the vertex's", T_SHADERS,
      more=(("glsl/chunks/gouraud_shading.glsl", "#else\nin vec4 v_color;", "#else\nflat in vec4 v_color;"),)),
    m("phong-no-renormalise", "Phong shading without renormalising the interpolated normal", "programs",
      "glsl/chunks/phong_shading.glsl", "return light0_color(v_P, normalize(v_N));",
      "return light0_color(v_P, v_N);", T_SHADERS),
    m("phong-vertex-normal-unmapped", "Phong's vertex stage passes the object-space normal", "programs",
      "glsl/chunks/phong_shading.glsl", "    v_N = N;  // @eq 5.4", "    v_N = in_N;  // @eq 5.4", T_SHADERS),
    m("shadow-clip-ignored", "the shadow pass's clip distance never written", "programs",
      "glsl/shadow.vert", "    clip_distance(in_P);", "    // clip_distance(in_P);", T_SHADOW),
    m("flat-first-vertex", "GL_FLAT from the first vertex (D3D's convention), not the last", "programs",
      GL, "ctx.provoking_vertex = moderngl.LAST_VERTEX_CONVENTION",
      "ctx.provoking_vertex = moderngl.FIRST_VERTEX_CONVENTION", T_SHADERS),
    # ---- the gl backend's fragment operations
    m("gl-depth-less", "GL_LESS for GL_LEQUAL", "fragment-ops", GL, 'ctx.depth_func = "<="',
      'ctx.depth_func = "<"', ("tests/test_state.py", "tests/test_equivalence.py")),
    m("gl-clear-colour", "a wrong clear colour: black whatever the scene says", "fragment-ops", GL,
      "fbo.clear(*frame.clear_color, depth=1.0)", "fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)",
      ("tests/test_state.py",)),
    m("gl-blend-equation-subtract", "GL_FUNC_SUBTRACT for GL_FUNC_ADD in the shadow's blend", "fragment-ops", GL,
      "ctx.blend_equation = moderngl.FUNC_ADD", "ctx.blend_equation = moderngl.FUNC_SUBTRACT", T_SHADOW),
    # ---- the frame builder
    m("blend-dst-one", "a blend factor: GL_ONE for GL_ONE_MINUS_SRC_ALPHA", "frame", FRAME,
      'dst: str = "GL_ONE_MINUS_SRC_ALPHA"', 'dst: str = "GL_ONE"', T_SHADOW),
    m("stencil-keep", "a stencil op: GL_KEEP on depth pass, so the shadow blends twice where it overlaps",
      "frame", FRAME, 'SHADOW_STENCIL = Stencil("GL_LESS", 2, 0xFF, "GL_REPLACE", "GL_REPLACE", "GL_REPLACE")',
      'SHADOW_STENCIL = Stencil("GL_LESS", 2, 0xFF, "GL_REPLACE", "GL_REPLACE", "GL_KEEP")', T_SHADOW),
    m("stencil-func-lequal", "a stencil function: GL_LEQUAL lets the shadow onto its own pixels again", "frame",
      FRAME, 'SHADOW_STENCIL = Stencil("GL_LESS", 2,', 'SHADOW_STENCIL = Stencil("GL_LEQUAL", 2,', T_SHADOW),
    m("light-before-view", "the light placed before the view transform (glLightfv in eye space)", "frame",
      FRAME, "position = glmath.transform_point(view, s.light_position)",
      "position = np.asarray(s.light_position, np.float32)", ("tests/test_scene.py", "tests/test_state.py")),
    m("rotation-axis", "glRotatef about (1, 0, 0) instead of the listing's (1, 1, 0)", "frame", FRAME,
      "model = glmath.rotate(view, s.angle, 1, 1, 0)", "model = glmath.rotate(view, s.angle, 1, 0, 0)",
      ("tests/test_state.py", "tests/test_equivalence.py")),
    m("normal-matrix-modelview", "the normal matrix taken as the modelview (frame builder)", "frame", FRAME,
      "glmath.normal_matrix(modelview) if lit else None", "np.asarray(modelview, np.float32)[:3, :3].copy() "
      "if lit else None", ("tests/test_glmath.py", "tests/test_state.py"),
      equivalent="every lit draw's modelview is a rotation (gluLookAt, glRotatef; the mesh's fit is in its "
                 "vertices): the inverse transpose is the upper 3x3 itself"),
    m("initial-normal", "GL's initial current normal taken as (0, 1, 0) instead of (0, 0, 1)", "frame", FRAME,
      'state = {"normal": np.array([0, 0, 1], np.float32)}', 'state = {"normal": np.array([0, 1, 0], np.float32)}',
      ("tests/test_state.py",),
      equivalent="the sphere (or mesh) is drawn before the axes and its last normal replaces the initial "
                 "current normal, so the initial value is never read"),
    m("marker-unrotated", "the marker translated in the view, not the rotated model", "frame", FRAME,
      "glmath.translate(model, x, y, z),\n", "glmath.translate(view, x, y, z),\n", ("tests/test_state.py",),
      equivalent="with angle 0 the model is the view; in every known request with a rotation the marker, at "
                 "the light, is off screen either way (sphere-light-near and the atlas's one marker: angle 0)"),
    m("marker-unlit", "the marker drawn unlit", "frame", FRAME, "             s.marker_color, True)",
      "             s.marker_color, False)", ("tests/test_state.py",)),
    m("shadow-lift-sign", "the shadow plane lowered by the lift instead of raised", "geometry",
      "src/shadelab/scene.py", "return (0.0, 1.0, 0.0, -(self.floor_height + self.shadow_lift))",
      "return (0.0, 1.0, 0.0, -(self.floor_height - self.shadow_lift))", T_GEOM),
    # ---- geometry
    m("shadow-matrix-sign", "the shadow matrix's sign: (P.L) I + L P^T", "geometry", GEOM,
      "m[r, c] = (dot if r == c else f32(0)) - f32(L[r] * P[c])",
      "m[r, c] = (dot if r == c else f32(0)) + f32(L[r] * P[c])", T_GEOM),
    m("shadow-matrix-transposed", "the shadow matrix transposed (L P^T as P L^T)", "geometry", GEOM,
      "m[r, c] = (dot if r == c else f32(0)) - f32(L[r] * P[c])",
      "m[r, c] = (dot if r == c else f32(0)) - f32(L[c] * P[r])", T_GEOM),
    m("floor-winding", "the floor's winding reversed", "geometry", GEOM,
      'table = {"fan": [[0, 1, 2], [0, 2, 3]], "pipeline": [[0, 1, 3], [1, 2, 3]]}',
      'table = {"fan": [[0, 2, 1], [0, 3, 2]], "pipeline": [[0, 3, 1], [1, 3, 2]]}', T_GEOM),
    m("floor-diagonal", "the floor quad split along the other diagonal", "geometry", GEOM,
      'table = {"fan": [[0, 1, 2], [0, 2, 3]],', 'table = {"fan": [[0, 1, 3], [1, 2, 3]],', T_GEOM),
    m("sphere-normals-swapped", "gluSphere's normals with sin and cos of the slice angle swapped", "geometry",
      GEOM, "np.stack([sa * s2b[j], ca * s2b[j], np.full_like(sa, c2b[j])], 1))",
      "np.stack([ca * s2b[j], sa * s2b[j], np.full_like(sa, c2b[j])], 1))", T_GEOM),
    m("sphere-top-fan-order", "gluSphere's top fan in the wrong order (slices 0..n, not n..0)", "geometry", GEOM,
      "fan(apex, emit(p[::-1], n[::-1]), slices + 1)", "fan(apex, emit(p, n), slices + 1)", T_GEOM),
    m("ejes-arrow-plus-z", "ejes()'s third arrowhead at +z instead of -z", "geometry", GEOM,
      "(0.0, 0.0, -5.0), (0.0, 0.1, -4.7), (0.0, -0.1, -4.7))", "(0.0, 0.0, 5.0), (0.0, 0.1, 4.7), (0.0, -0.1, 4.7))",
      T_GEOM),
    # ---- lighting.py (the NumPy side)
    m("py-lambert-abs", "abs(N.L) (NumPy side)", "lighting", LIGHTING, "return np.maximum(dot(N, L), 0.0)  # @eq 5.1.1",
      "return np.abs(dot(N, L))  # @eq 5.1.1", T_PY),
    m("py-reflect-L", "reflect(L, N): R = L - 2 (N.L) N (NumPy side)", "lighting", LIGHTING,
      "R = 2.0 * dot(N, L)[..., None] * N - L", "R = L - 2.0 * dot(N, L)[..., None] * N", T_PY),
    m("py-local-viewer-sign", "the local viewer's sign (NumPy side)", "lighting", LIGHTING,
      "return normalize(-P) if local_viewer", "return normalize(P) if local_viewer", T_PY),
    m("py-distance-dropped", "the distance factor dropped (NumPy side)", "lighting", LIGHTING,
      "d = distance_factor(k, dist) if tuple(k) != (1.0, 0.0, 0.0) else np.ones(dist.shape)",
      "d = np.ones(dist.shape)", T_PY),
    m("py-half-exponent", "(N.H)^(n/2) (NumPy side)", "lighting", LIGHTING,
      "np.power(np.maximum(cosine, 0.0), n), 0.0)", "np.power(np.maximum(cosine, 0.0), n / 2.0), 0.0)",
      T_PY),
    m("py-light-ambient-unattenuated", "the light's ambient not attenuated (NumPy side)", "lighting", LIGHTING,
      "scene_terms = (rgb(ambient(Ka[:3], Ia_model)), rgb(Ke[:3]))  # @eq 5.1.2 scene ambient (+ emission)\n"
      "    light_terms = ((1.0, rgb(ambient(Ka[:3], Ia))),",
      "scene_terms = (rgb(ambient(Ka[:3], Ia_model)) + rgb(ambient(Ka[:3], Ia)), rgb(Ke[:3]))"
      "  # @eq 5.1.2 scene ambient (+ emission)\n"
      "    light_terms = ((0.0, rgb(ambient(Ka[:3], Ia))),", T_PY),
    # ---- the NumPy rasterizer
    m("raster-top-left", "the fill rule: top-right edges own their pixel centres instead of left-bottom",
      "rasterizer", TRIANGLES, "owns = (dy < 0) | ((dy == 0) & (dx > 0))", "owns = (dy > 0) | ((dy == 0) & (dx < 0))",
      T_NUMPY),
    m("raster-screen-linear", "interpolation screen-linear instead of perspective-correct", "rasterizer", INTERP,
      "    q = lam * inv_w\n", "    q = lam * 1.0\n", T_NUMPY),
    m("raster-bbox-one-more", "the snapped bounding box one pixel wider on the right", "rasterizer", TRIANGLES,
      "x1 = ((hi(X) + FIXED_ONE - 1) >> FIXED_ORDER) - 1", "x1 = ((hi(X) + FIXED_ONE - 1) >> FIXED_ORDER)",
      T_NUMPY, equivalent="the bounding box only bounds the candidates: the edge functions decide coverage, "
                          "so an extra column of candidates adds no fragment"),
    m("raster-depth-less", "GL_LESS for GL_LEQUAL (NumPy fragment operations)", "rasterizer", FOPS,
      "ok = zq <= depth[pix]", "ok = zq < depth[pix]", T_NUMPY,
      equivalent="this test serves only the draws without stencil or blending in a frame that has a stencilled "
                 "or blended draw (sphere, floor, axes); none of their fragments ties the depth already "
                 "there: the shadow, whose depth does tie the floor's, takes the primitive-order path"),
    m("raster-stencil-less-swapped", "GL_LESS compares s < ref instead of ref < s", "rasterizer", FOPS,
      '"GL_LESS": lambda ref, s: ref < s,', '"GL_LESS": lambda ref, s: s < ref,', T_NUMPY + T_SHADOW),
    m("raster-blend-dst-src", "the destination's blend factor taken from the source factor", "rasterizer", FOPS,
      "mul_unorm8(dst, blend_factor(b.dst, src, 255))", "mul_unorm8(dst, blend_factor(b.src, src, 255))",
      T_NUMPY + T_SHADOW),
    # ---- the witness (real fixed-function GL)
    m("witness-depth-less", "GL_LESS for GL_LEQUAL in the witness", "witness", LEGACY,
      "GL.glDepthFunc(GL.GL_LEQUAL)", "GL.glDepthFunc(GL.GL_LESS)", T_WITNESS),
    m("witness-infinite-viewer", "the witness never sets the local viewer", "witness", LEGACY,
      "GL.GL_TRUE if f.local_viewer else GL.GL_FALSE", "GL.GL_FALSE", T_WITNESS),
    m("witness-flat-smooth", "the witness always GL_SMOOTH", "witness", LEGACY,
      'GL.glShadeModel(GL.GL_FLAT if f.shading == "flat" else GL.GL_SMOOTH)', "GL.glShadeModel(GL.GL_SMOOTH)",
      T_WITNESS),
]


# ---- operator mutants, generated mechanically over the chunks and maths/lighting.py ----------

OPERATORS = [(" <= ", " < "), (" < ", " <= "), (" >= ", " > "), (" > ", " >= "), (" == ", " != "),
             (" != ", " == "), (" + ", " - "), (" - ", " + "), (" * ", " / "), ("0.0", "1.0"), ("1.0", "0.0"),
             ("(-", "(")]
GENERATED_FILES = ("glsl/exact/chunks/basic_lighting.glsl", "glsl/chunks/distance_factor.glsl",
                   "glsl/chunks/specular_blinn.glsl", "glsl/chunks/specular_phong.glsl",
                   "glsl/chunks/basic_lighting.glsl", "src/shadelab/maths/lighting.py")


def _code(line: str, python: bool) -> str:
    """The line without its comment."""
    mark = "#" if python else "//"
    return line.split(mark, 1)[0]


LIMITS = {"glsl/exact/chunks/basic_lighting.glsl": 8, "src/shadelab/maths/lighting.py": 6}
NAMES = {"<=": "le", "<": "lt", ">=": "ge", ">": "gt", "==": "eq", "!=": "ne", "+": "plus", "-": "minus",
         "*": "times", "/": "div", "(-": "neg", "(": "pos", "0.0": "zero", "1.0": "one"}


def generated(root: Path, limit_per_file: int = 3) -> list[Mutant]:
    """Operator mutants over GENERATED_FILES: each code line (outside comments and docstrings)
    once per operator it holds; per file, at most LIMITS (else limit_per_file) of them, taken
    round-robin over the operators so that each kind is tried. The whole line is the snippet,
    so it must be unique in its file."""
    out = []
    for rel in GENERATED_FILES:
        text = (root / rel).read_text()
        python = rel.endswith(".py")
        by_op: dict = {}
        in_doc = False
        for line in text.splitlines(keepends=True):
            if python and line.count('"""') % 2 == 1:
                in_doc = not in_doc
                continue
            code = _code(line, python)
            if in_doc or not code.strip() or text.count(line) != 1 or (python and (
                    '"""' in line or code.strip().startswith(("def ", "from ", "import ")))):
                continue
            for a, b in OPERATORS:
                i = code.find(a)
                if i < 0 or (a == "(-" and python):
                    continue
                by_op.setdefault(a, []).append((line, line[:i] + b + line[i + len(a):], a, b))
        picked, k = [], 0
        limit = LIMITS.get(rel, limit_per_file)
        while len(picked) < limit and any(len(v) > k for v in by_op.values()):
            picked += [v[k] for v in by_op.values() if len(v) > k][:limit - len(picked)]
            k += 1
        stem = Path(rel).stem + ("-exact" if "/exact/" in rel else "")
        area = "lighting" if python else ("glsl-exact" if "/exact/" in rel else "glsl-plain")
        for j, (line, new, a, b) in enumerate(picked, 1):
            out.append(Mutant(f"op-{stem}-{j}-{NAMES[a.strip() or a]}-{NAMES[b.strip() or b]}",
                              f"operator {a.strip()!r} -> {b.strip()!r} in: {line.strip()}", area,
                              ((rel, line, new),), T_PY if python else (T_SHADERS if "/exact/" in rel else T_PLAIN),
                              generated=True))
    return out


# why no reference catches a mutant that changes a gl picture of a known request: the pictures it
# changes are of requests only a scene file makes (no render flag sets them)
NOT_FOR_REFERENCES = {
    "shadow-clip-ignored": "only a caster that crosses the floor's plane shows the clip, and only a scene file moves "
                           "the floor (floor.height): the atlas's clip mode does",
    "gl-clear-colour": "every chapter scene clears to black, and only a scene file sets another clear colour "
                       "(output.clear_color): the atlas's grey-cleared shadow modes do",
}


# why a generated mutant changes no picture of a known request, where the campaign found one
GENERATED_EQUIVALENT = {
    "op-lighting-3-gt-ge": "only a zero vector has length 0, and no known request normalizes one (a point at "
                           "the eye or exactly at the light)",
}


def catalogue(root: Path, generate: bool = True) -> list[Mutant]:
    made = [dataclasses.replace(g, equivalent=GENERATED_EQUIVALENT.get(g.name, "")) for g in generated(root)]
    return HAND + (made if generate else [])


# ---- the read-outs: the code that computes a number or a verdict a person reads ----------------
# No picture changes under these mutants, so the pixel probes and the render digests say nothing
# of them: shadelab.bench.mutation_readout runs the suite on each (CI mode, -x) and calls one
# equivalent only where the catalogue shows why in words and the whole suite passes.

COMPARE = "src/shadelab/qa/compare.py"
CHECK = "src/shadelab/qa/check.py"
PIXELDIFF = "src/shadelab/qa/pixeldiff.py"
JS_LIGHTING = "src/shadelab/teach/playground/lighting.js"
JS_INSPECTOR = "src/shadelab/teach/playground/inspector.js"
JS_LESSONS = "src/shadelab/teach/playground/lessons.js"
JUDGING = "src/shadelab/teach/judging.py"
HEADLINE = "src/shadelab/bench/headline.py"

T_COMPARE = ("tests/test_compare_boundaries.py", "tests/test_compare.py")
T_CHECK = ("tests/test_compare_boundaries.py", "tests/test_check.py")
T_INSPECTOR = ("tests/test_inspector_space.py", "tests/test_inspector.py")
T_JUDGING = ("tests/test_judging_boundaries.py", "tests/test_checker_mistakes.py", "tests/test_teach_exercises.py")
T_LESSONS = ("tests/test_judging_boundaries.py", "tests/test_playground_lessons.py")
T_HEADLINE = ("tests/test_headline_figures.py", "tests/test_bench_ratios.py", "tests/test_bench.py")

READOUT = [
    # ---- shadelab compare: idiff's rule and the edge rule
    m("compare-failpercent-one-more", "one pixel more through than --failpercent allows", "compare", COMPARE,
      "if c.nfail > allowed:", "if c.nfail > allowed + 1:", T_COMPARE),
    m("compare-failpercent-at-count", "the allowed count itself fails (>= for >)", "compare", COMPARE,
      "if c.nfail > allowed:", "if c.nfail >= allowed:", T_COMPARE),
    m("compare-percent-as-fraction", "--failpercent read as a fraction of one (no / 100)", "compare", COMPARE,
      "allowed = th.failpercent / 100.0 * c.npixels", "allowed = th.failpercent * c.npixels", T_COMPARE),
    m("compare-hardfail-at-limit", "a difference equal to --hardfail fails (>= for >)", "compare", COMPARE,
      "elif th.hardfail is not None and c.maxerror > th.hardfail:",
      "elif th.hardfail is not None and c.maxerror >= th.hardfail:", T_COMPARE),
    m("compare-hardfail-ignored", "--hardfail never applied", "compare", COMPARE,
      "elif th.hardfail is not None and c.maxerror > th.hardfail:", "elif False:", T_COMPARE),
    m("compare-warnpercent-at-count", "the warn count itself warns (>= for >)", "compare", COMPARE,
      "warned = c.nwarn > th.warnpercent / 100.0 * c.npixels",
      "warned = c.nwarn >= th.warnpercent / 100.0 * c.npixels", T_COMPARE),
    m("compare-warn-counts-fails", "the warning judged on the fail count", "compare", COMPARE,
      "warned = c.nwarn > th.warnpercent / 100.0 * c.npixels",
      "warned = c.nfail > th.warnpercent / 100.0 * c.npixels", T_COMPARE),
    m("edges-failpercent-one-more", "with --edges, one pixel more through than --failpercent allows", "compare",
      COMPARE, "if nfail > th.failpercent / 100.0 * n:", "if nfail > th.failpercent / 100.0 * n + 1:", T_COMPARE),
    m("edges-edge-failpercent-at-count", "the allowed count at edges itself fails (>= for >)", "compare", COMPARE,
      'elif e["ndiffer"] > th.edge_failpercent / 100.0 * n:',
      'elif e["ndiffer"] >= th.edge_failpercent / 100.0 * n:', T_COMPARE),
    m("edges-hardfail-ignored", "with --edges, --hardfail never applied", "compare", COMPARE,
      "elif th.hardfail is not None and judged.max() > th.hardfail:", "elif False:", T_COMPARE),
    m("edges-of-a-only", "an edge found in A only, not in A or B", "compare", COMPARE,
      "return (spread(lo_a, hi_a) > contrast) | (spread(lo_b, hi_b) > contrast)",
      "return spread(lo_a, hi_a) > contrast", T_COMPARE),
    m("edges-contrast-at-limit", "a range equal to --edge-contrast is an edge (>= for >)", "compare", COMPARE,
      "return (spread(lo_a, hi_a) > contrast) | (spread(lo_b, hi_b) > contrast)",
      "return (spread(lo_a, hi_a) >= contrast) | (spread(lo_b, hi_b) >= contrast)", T_COMPARE),
    m("edges-excused-entirely", "pixels at edges excused whatever their colour (Skia's Sobel rule)", "compare",
      COMPARE, "judged = np.where(zone, outside, d)", "judged = np.where(zone, 0.0, d)", T_COMPARE),
    m("edges-count-outside", "the pixels at edges counted by their distance outside, not their difference",
      "compare", COMPARE, "differ = zone & (d > th.fail)", "differ = zone & (outside > th.fail)", T_COMPARE),
    m("edges-one-sided-neighbourhood", "only B judged against A's neighbourhood, not A against B's", "compare",
      COMPARE, "out = np.maximum(np.maximum(lo_a - b, b - hi_a), np.maximum(lo_b - a, a - hi_b))",
      "out = np.maximum(lo_a - b, b - hi_a)", T_COMPARE),
    # ---- shadelab check: its pass rule and its figures
    m("check-within1-at-share", "a share equal to --min-within1 fails (<= for <)", "check", CHECK,
      'if r["within1"] < args.min_within1:', 'if r["within1"] <= args.min_within1:', T_CHECK),
    m("check-within2-reads-within1", "--min-within2 judged on the share within 1/255", "check", CHECK,
      'if r["within2"] < args.min_within2:', 'if r["within1"] < args.min_within2:', T_CHECK),
    m("check-max-diff-at-limit", "a largest difference equal to --max-diff fails (>= for >)", "check", CHECK,
      'if r["max_diff"] > args.max_diff:', 'if r["max_diff"] >= args.max_diff:', T_CHECK),
    m("check-coverage-at-limit", "a coverage difference equal to --max-coverage-diff fails", "check", CHECK,
      'r.get("coverage_diff", 0) > args.max_coverage_diff:', 'r.get("coverage_diff", 0) >= args.max_coverage_diff:',
      T_CHECK),
    m("check-status-last-wins", "the exit status of the last comparison only (--against, several backends)",
      "check", CHECK, 'status = status or (OK if r["pass"] else FAIL)', 'status = OK if r["pass"] else FAIL',
      T_CHECK),
    m("check-within-strict", "within k/255 read as under k/255 (the share's <= as <)", "check", PIXELDIFF,
      "return _share(d <= k, where)", "return _share(d < k, where)", T_CHECK),
    # ---- the playground's pixel inspector (JS), against readPixels in Chromium
    m("inspector-kq-dist", "the distance factor with kq dist instead of kq dist^2", "inspector", JS_LIGHTING,
      "F(F(k[2] * dist) * dist)", "F(k[2] * dist)", T_INSPECTOR),
    m("inspector-kl-dropped", "the distance factor without its linear term", "inspector", JS_LIGHTING,
      "F(k[0] + F(k[1] * dist))", "k[0]", T_INSPECTOR),
    m("inspector-multiplies-by-d", "the light's terms multiplied by d, not by GL's 1 / d", "inspector", JS_LIGHTING,
      "const attenuation = F(1 / d);", "const attenuation = d;", T_INSPECTOR),
    m("inspector-local-viewer-sign", "the local viewer's V = normalize(P), away from the eye", "inspector",
      JS_LIGHTING, "const V = u.local_viewer ? V3.normalize(V3.neg(P)) : [0, 0, 1];",
      "const V = u.local_viewer ? V3.normalize(P) : [0, 0, 1];", T_INSPECTOR),
    m("inspector-models-swapped", "Blinn's N.H read for Phong's R.V and the other way", "inspector", JS_LIGHTING,
      "const phong = u.specular_model === 1;", "const phong = u.specular_model === 0;", T_INSPECTOR),
    m("inspector-reflect-half", "R = (N.L) N - L: the factor 2 of reflect lost", "inspector", JS_LIGHTING,
      "V3.sub(V3.scale(N, F(2 * NdotL)), L)", "V3.sub(V3.scale(N, NdotL), L)", T_INSPECTOR),
    m("inspector-light-ambient-unattenuated", "the light's ambient Ka Ia not divided by d", "inspector",
      JS_LIGHTING, 'V3.scale(V3.mul(Ka, V3.of(u["light0.Ia"])), attenuation));',
      'V3.mul(Ka, V3.of(u["light0.Ia"])));', T_INSPECTOR),
    m("inspector-gouraud-equal-weights", "Gouraud's three intensities mixed with equal weights", "inspector",
      JS_INSPECTOR, "const vs = h.tri.map(vertex), w = h.weights.map(F);",
      "const vs = h.tri.map(vertex), w = [1 / 3, 1 / 3, 1 / 3];", T_INSPECTOR),
    m("inspector-phong-unnormalised", "Phong's interpolated normal read without renormalising", "inspector",
      JS_INSPECTOR, "const N = V3.normalize(Nraw), lit = light0Color(u, P, N);",
      "const N = Nraw, lit = light0Color(u, P, N);", T_INSPECTOR),
    # ---- the checker's judging rule and tolerances (Python) and the page's port of it (JS)
    m("judging-nonfinite-passes", "the finiteness test dropped from close()", "judging", JUDGING,
      "ok = np.isfinite(got) & (np.abs(got - expected) <= atol + rtol * np.abs(expected))",
      "ok = np.abs(got - expected) <= atol + rtol * np.abs(expected)", T_JUDGING,
      equivalent="a NaN or infinite result fails the tolerance comparison by itself: NaN compares false, and "
                 "|inf - b| is inf, over any finite bound, for every finite b; every expected value and mistake "
                 "model the checker compares with is finite (tests/test_judging_boundaries.py::"
                 "test_what_the_checker_compares_with_is_finite); only an infinite one would tell the two apart"),
    m("judging-any-sample-passes", "the answer passes when any sample is close, not every one", "judging",
      JUDGING, "verdict = Verdict(bool(ok.all()), len(ok), int((~ok).sum()))",
      "verdict = Verdict(bool(ok.any()), len(ok), int((~ok).sum()))", T_JUDGING),
    m("judging-model-any-sample", "a mistake named when its model matches any sample, not every one", "judging",
      JUDGING, "hinted = bool(close(got, model, rtol, atol).all())",
      "hinted = bool(close(got, model, rtol, atol).any())", T_JUDGING),
    m("judging-explains-any-failure", "a mistake named when it explains any failing sample, not every one",
      "judging", JUDGING, "hinted = bool(np.asarray(explains, bool)[~ok].all())",
      "hinted = bool(np.asarray(explains, bool)[~ok].any())", T_JUDGING),
    m("judging-rtol-loose", "the relative tolerance a hundred times looser (2e-2)", "judging", JUDGING,
      "RTOL, ATOL = 2e-4, 2e-5", "RTOL, ATOL = 2e-2, 2e-5", T_JUDGING),
    m("judging-first-last", "the last failing input reported as the first", "judging", JUDGING,
      "verdict.first_index = int(np.flatnonzero(~ok)[0])", "verdict.first_index = int(np.flatnonzero(~ok)[-1])",
      T_JUDGING),
    m("lesson-any-sample-passes", "the page passes an answer when any sample is close", "lesson-judging",
      JS_LESSONS, "if (ok.every(Boolean)) return", "if (ok.some(Boolean)) return", T_LESSONS),
    m("lesson-model-any-sample", "the page names a mistake whose model matches any sample", "lesson-judging",
      JS_LESSONS, "? got.every((_, i) => close(got, m.model, i))", "? got.some((_, i) => close(got, m.model, i))",
      T_LESSONS),
    m("lesson-explains-any-failure", "the page names a mistake that explains any failing sample", "lesson-judging",
      JS_LESSONS, ": ok.every((o, i) => o || m.explains[i])", ": ok.some((o, i) => !o && m.explains[i])", T_LESSONS),
    m("lesson-nonfinite-passes", "the finiteness test dropped from the page's close()", "lesson-judging",
      JS_LESSONS, "Number.isFinite(x) && Math.abs(x - b[i][c]) <= atol + rtol * Math.abs(b[i][c])",
      "Math.abs(x - b[i][c]) <= atol + rtol * Math.abs(b[i][c])", T_LESSONS,
      equivalent="as in Python: NaN compares false and |Infinity - b| exceeds any finite bound; the page's "
                 "expected values and models come from lesson_data, every one finite (it refuses any other, and "
                 "tests/test_judging_boundaries.py::test_what_the_checker_compares_with_is_finite holds it); got is "
                 "a Float32Array's numbers, never a string or null that Math.abs would coerce"),
    m("lesson-first-last", "the page reports the last failing input as the first", "lesson-judging", JS_LESSONS,
      "first: ok.indexOf(false)", "first: ok.lastIndexOf(false)", T_LESSONS),
    # ---- the bench's headline: its ratios and their goals
    m("headline-pyrender-inverted", "gl/pyrender taken as pyrender's ms over gl's", "bench-headline", HEADLINE,
      'v = ms["gl"] / ms["pyrender"]', 'v = ms["pyrender"] / ms["gl"]', T_HEADLINE),
    m("headline-sweep-inverted", "sweep/bare taken as the bare frames' ms over the sweep's", "bench-headline",
      HEADLINE, "ratios.append(s[0] / b[0])", "ratios.append(b[0] / s[0])", T_HEADLINE),
    m("headline-cold-mean", "the cold start's figure the mean of the runs, not their median", "bench-headline",
      HEADLINE, 'out["cold_render_s_median"] = statistics.median(cold)',
      'out["cold_render_s_median"] = statistics.mean(cold)', T_HEADLINE),
    m("headline-auto-equal-is-worse", "auto's share within 2/255 equal to 50x50's read as worse", "bench-headline",
      HEADLINE, "a['within2_auto'] >= a['within2_50'] - 1e-4", "a['within2_auto'] > a['within2_50'] + 1e-4",
      T_HEADLINE),
    m("headline-line-sides-swapped", "a ratio's line gives each backend the other's ms/frame", "bench-headline",
      HEADLINE, "{a} {r[a + '_ms']:.2f} ms, {b} {r[b + '_ms']:.2f} ms per frame",
      "{a} {r[b + '_ms']:.2f} ms, {b} {r[a + '_ms']:.2f} ms per frame", T_HEADLINE),
    m("headline-auto-pairs-any-size", "auto paired with the chapter's 50x50 at another size", "bench-headline",
      HEADLINE, 'b = rows.get((scene, size, shading, "50"))',
      'b = next((v for k, v in rows.items() if k[0] == scene and k[2] == shading and k[3] == "50"), None)',
      T_HEADLINE),
    m("headline-ratio-inverted", "a side-by-side ratio taken as b / a", "bench-headline", HEADLINE,
      "ratios.append(statistics.median(these[a]) / statistics.median(these[b]))",
      "ratios.append(statistics.median(these[b]) / statistics.median(these[a]))", T_HEADLINE),
    m("headline-ratio-mean-of-rounds", "the headline ratio the last round's, not the rounds' median",
      "bench-headline", HEADLINE, '"ratio": statistics.median(ratios), "spread": [min(ratios), max(ratios)]',
      '"ratio": ratios[-1], "spread": [min(ratios), max(ratios)]', T_HEADLINE),
]

# ---- the grader's scores and partial credit (shadelab exercise grade)
GRADE = "src/shadelab/teach/grade.py"
T_GRADE = ("tests/test_grade_scores.py", "tests/test_grade.py")

READOUT += [
    m("grade-all-or-nothing", "an exercise scored all or nothing: no partial credit for the steps that pass",
      "grade", GRADE, "return sum(weights[s] for s in STEPS if",
      "return 0.0 if not all(steps.get(s) == \"pass\" for s in STEPS) else sum(weights[s] for s in STEPS if",
      T_GRADE),
    m("grade-not-run-scores", "a step that never ran (after a failing one) scored as passed", "grade", GRADE,
      'if steps.get(s) == "pass" and not (s == "samples" and fitted)',
      'if steps.get(s) != "fail" and not (s == "samples" and fitted)', T_GRADE),
    m("grade-hidden-ignored", "an answer fitted to the shown inputs (the hidden ones fail) keeps the samples points",
      "grade", GRADE, 'fitted = bool(hidden and hidden["failed"])', "fitted = False", T_GRADE),
    m("grade-hidden-not-a-fail", "an answer fitted to the shown inputs reported as a pass", "grade", GRADE,
      'elif hidden and hidden["failed"] and steps["samples"] == "pass":', "elif False:", T_GRADE),
    m("grade-max-is-earned", "an exercise's max_score the points earned, not the weights' sum", "grade", GRADE,
      "_score(steps, weights, hidden), sum(weights.values()), steps,",
      "_score(steps, weights, hidden), _score(steps, weights, hidden), steps,", T_GRADE),
    m("grade-missing-no-max", "a missing exercise out of the student's max_score (0 of 0, not 0 of 4)", "grade",
      GRADE, '"missing", 0.0, max_score, detail=', '"missing", 0.0, 0.0, detail=', T_GRADE),
    m("grade-samples-weight-one", "the samples step worth 1 point, not the guide's 2", "grade", GRADE,
      'DEFAULT_WEIGHTS = {"compile": 1.0, "samples": 2.0, "renders": 1.0}',
      'DEFAULT_WEIGHTS = {"compile": 1.0, "samples": 1.0, "renders": 1.0}', T_GRADE),
    m("grade-summary-max-largest", "the summary row's max_score the largest exercise's, not their sum", "grade",
      GRADE, '"max_score": _number(sum(r.max_score for r in mine)),', '"max_score": _number(max(r.max_score for r in '
      'mine)),', T_GRADE),
    m("grade-summary-passed-by-score", "the summary's \"N of M passed\" counting any exercise with points", "grade",
      GRADE, 'passed = sum(r.status == "pass" for r in mine)', "passed = sum(r.score > 0 for r in mine)", T_GRADE),
    m("grade-results-score-is-max", "results.json's score the points possible, not the points earned", "grade",
      GRADE, 'return {"score": _number(sum(r.score for r in rows)),',
      'return {"score": _number(sum(r.max_score for r in rows)),', T_GRADE),
    m("grade-results-passed-by-score", "a results.json test passed when it earned any points", "grade", GRADE,
      '"status": "passed" if r.status == "pass" else "failed"', '"status": "passed" if r.score > 0 else "failed"',
      T_GRADE),
    m("grade-number-truncated", "a fractional score written as its integer part (1.5 as 1)", "grade", GRADE,
      "return int(x) if float(x).is_integer() else round(x, 4)", "return int(x)", T_GRADE),
    m("grade-weight-zero-refused", "a weight of 0 refused (a step that counts for nothing)", "grade", GRADE,
      "math.isfinite(value) and 0 <= value <= MAX_WEIGHT):", "math.isfinite(value) and 0 < value <= MAX_WEIGHT):",
      T_GRADE),
    m("grade-all-zero-accepted", "weights that are all 0 accepted (every score 0 of 0)", "grade", GRADE,
      "if not sum(weights.values()) > 0:", "if not sum(weights.values()) >= 0:", T_GRADE),
]

# ---- the atlas: the figures a card prints and the predictions it holds them to
ATLAS = "src/shadelab/atlas/__init__.py"
ATLAS_PAGE = "src/shadelab/atlas/page.py"
ATLAS_SHADING = "src/shadelab/atlas/shading.py"
ATLAS_GEOMETRY = "src/shadelab/atlas/geometry.py"
T_ATLAS = ("tests/test_atlas_figures.py", "tests/test_atlas.py")

READOUT += [
    m("atlas-card-columns-shifted", "a card's table: the predicted figures under \"measured\"", "atlas",
      ATLAS_PAGE, 'rows=[[_fmt(v), _fmt(e["measured"][k]), *(_fmt(ys[k]) for _, ys in columns)]',
      'rows=[[_fmt(v), *(_fmt(ys[k]) for _, ys in columns), _fmt(e["measured"][k])]', T_ATLAS),
    m("atlas-fmt-two-digits", "a card's figures to 2 significant digits, not 4", "atlas", ATLAS_PAGE,
      'return f"{v:.4g}"', 'return f"{v:.2g}"', T_ATLAS),
    m("atlas-threshold-unit-lost", "a card's threshold without its unit (2, not 2/255)", "atlas", ATLAS_PAGE,
      'return f"{_fmt(v)}/255"', 'return f"{_fmt(v)}"', T_ATLAS),
    m("atlas-csv-first-prediction", "atlas.csv gives every value the first value's prediction", "atlas", ATLAS,
      '"predicted": e["predicted"][k] if e["predicted"] else "",',
      '"predicted": e["predicted"][0] if e["predicted"] else "",', T_ATLAS),
    m("atlas-csv-last-measured", "atlas.csv gives every value the last value's figure", "atlas", ATLAS,
      '"measured": e["measured"][k], "unit": e["unit"],', '"measured": e["measured"][-1], "unit": e["unit"],',
      T_ATLAS),
    m("atlas-half-diagonal-whole", "the highlight's farthest point a whole quad diagonal from a vertex, not half",
      "atlas", ATLAS_SHADING, "return 0.5 * math.hypot(2 * math.pi / slices, math.pi / stacks)",
      "return math.hypot(2 * math.pi / slices, math.pi / stacks)", T_ATLAS),
    m("atlas-half-diagonal-edge", "the quad's half edge along the slices, not its half diagonal", "atlas",
      ATLAS_SHADING, "return 0.5 * math.hypot(2 * math.pi / slices, math.pi / stacks)",
      "return 0.5 * 2 * math.pi / slices", T_ATLAS),
    m("atlas-distance-factor-far-side", "the largest distance factor taken at the far side of the sphere",
      "atlas", ATLAS_SHADING, "dist = max(np.linalg.norm(L) - s.sphere_radius, 0.0)",
      "dist = np.linalg.norm(L) + s.sphere_radius", T_ATLAS),
    m("atlas-gap-bound-sagitta", "the outline's mean gap bounded by the whole sagitta, not two thirds of it",
      "atlas", ATLAS_GEOMETRY, "return 2.0 / 3.0 * R * (1 - math.cos(delta / 2))",
      "return R * (1 - math.cos(delta / 2))", T_ATLAS),
    m("atlas-dark-side-whole-gamma", "the dark side's step 255 sin(gamma)^n, not sin(gamma / 2)^n", "atlas",
      ATLAS_SHADING, "predicted.append(255.0 * math.sin(math.radians(gamma) / 2) ** n)",
      "predicted.append(255.0 * math.sin(math.radians(gamma)) ** n)", T_ATLAS),
    m("atlas-shininess-zero-kept", "n = 0's predicted loss 255 d e^(-1/e) (what is kept), not 255 d (1 - e^(-1/e))",
      "atlas", ATLAS_SHADING, "predicted.append(255.0 * max_distance_factor(s) * (1 - math.exp(-1 / math.e)))",
      "predicted.append(255.0 * max_distance_factor(s) * math.exp(-1 / math.e))", T_ATLAS),
]

# the functions whose lines the read-outs' operator mutants are generated over: (path, the line
# that opens the function, its likely killers, its area)
READOUT_FUNCTIONS = (
    (COMPARE, "def compare_bufs(", T_COMPARE, "compare"),
    (COMPARE, "def judge_with_edges(", T_COMPARE, "compare"),
    (COMPARE, "def edge_groups(", T_COMPARE, "compare"),
    (CHECK, "def run(", T_CHECK, "check"),
    (JS_LIGHTING, "function distanceFactor(", T_INSPECTOR, "inspector"),
    (JS_LIGHTING, "function light0Color(", T_INSPECTOR, "inspector"),
    (JUDGING, "def close(", T_JUDGING, "judging"),
    (JUDGING, "def judge(", T_JUDGING, "judging"),
    (JS_LESSONS, "  judge(l, got) {", T_LESSONS, "lesson-judging"),
    (HEADLINE, "def side_by_side(", T_HEADLINE, "bench-headline"),
    (HEADLINE, "def auto_against_chapter(", T_HEADLINE, "bench-headline"),
    (GRADE, "def _score(", T_GRADE, "grade"),
    (GRADE, "def summary(", T_GRADE, "grade"),
    (GRADE, "def results_json(", T_GRADE, "grade"),
    (GRADE, "def read_weights(", T_GRADE, "grade"),
    (ATLAS_SHADING, "def max_distance_factor(", T_ATLAS, "atlas"),
    (ATLAS_GEOMETRY, "def mean_gap_bound_px(", T_ATLAS, "atlas"),
    (ATLAS_PAGE, "def card_view(", T_ATLAS, "atlas"),
    (ATLAS_PAGE, "def _amount(", T_ATLAS, "atlas"),
)
READOUT_OPERATORS = [(" <= ", " < "), (" < ", " <= "), (" >= ", " > "), (" > ", " >= "), (" + ", " - "),
                     (" - ", " + "), (" * ", " / "), (" / ", " * "), (".all()", ".any()"), (".every(", ".some(")]
# == and != too in the areas added with them (the earlier areas' generated mutants keep their names)
EQUALITY = {area: [(" == ", " != "), (" != ", " == ")] for area in ("grade", "atlas", "bench-headline")}
NAMES.update({"/": "div", ".all()": "all", ".any()": "any", ".every(": "every", ".some(": "some"})


def function_lines(text: str, opener: str) -> list[str]:
    """The body of the function that the line holding `opener` opens: the lines after it up to the
    first non-blank one indented no deeper than it (Python's dedent, JS's closing brace)."""
    lines = text.splitlines(keepends=True)
    start = next((i for i, line in enumerate(lines) if opener in line), None)
    if start is None:
        raise MutantError(f"no line opens {opener.strip()!r} (re-anchor READOUT_FUNCTIONS)")
    indent = len(lines[start]) - len(lines[start].lstrip())
    body = []
    for line in lines[start + 1:]:
        if line.strip() and len(line) - len(line.lstrip()) <= indent:
            break
        body.append(line)
    return body


def _in_string(code: str, i: int) -> bool:
    """Is column i inside a string literal (a message's text, not the code's operator)?"""
    return any(code[:i].count(q) % 2 == 1 for q in ('"', "'", "`"))


def _mutated(root: Path, mutant: Mutant) -> tuple:
    """The files' texts after the mutant's edits: (path, text) each."""
    return tuple((rel, (root / rel).read_text().replace(a, b, 1)) for rel, a, b in mutant.edits)


def readout_generated(root: Path, limit_per_function: int = 3) -> list[Mutant]:
    """Operator mutants over READOUT_FUNCTIONS, as generated() makes them over the chunks: each
    code line once per operator it holds, at most limit_per_function a function, round-robin
    over the operators; the whole line is the snippet, so it must be unique in its file. One
    that makes the same file as a hand-written mutant is left out."""
    out = []
    hand = {_mutated(root, mm) for mm in READOUT}
    for rel, opener, tests, area in READOUT_FUNCTIONS:
        text = (root / rel).read_text()
        python = rel.endswith(".py")
        by_op: dict = {}
        try:
            body = function_lines(text, opener)
        except MutantError as e:
            raise MutantError(f"{rel}: {e}") from None
        for line in body:
            code = _code(line, python)
            if not code.strip() or text.count(line) != 1 or code.strip().startswith(('"""', "return {", "out =")):
                continue
            for a, b in READOUT_OPERATORS + EQUALITY.get(area, []):
                i = code.find(a)
                new = line[:i] + b + line[i + len(a):]
                if i >= 0 and not _in_string(code, i) and ((rel, text.replace(line, new, 1)),) not in hand:
                    by_op.setdefault(a, []).append((line, new, a, b))
        picked, k = [], 0
        while len(picked) < limit_per_function and any(len(v) > k for v in by_op.values()):
            picked += [v[k] for v in by_op.values() if len(v) > k][:limit_per_function - len(picked)]
            k += 1
        stem = Path(rel).stem + "-" + opener.split("(")[0].split()[-1]
        for j, (line, new, a, b) in enumerate(picked, 1):
            out.append(Mutant(f"op-{stem}-{j}-{NAMES[a.strip()]}-{NAMES[b.strip()]}",
                              f"operator {a.strip()!r} -> {b.strip()!r} in: {line.strip()}", area,
                              ((rel, line, new),), tests, generated=True))
    return out


# why a generated read-out mutant changes nothing a person reads, where the campaign found one
READOUT_EQUIVALENT: dict = {}


def readout_catalogue(root: Path, generate: bool = True) -> list[Mutant]:
    made = [dataclasses.replace(g, equivalent=READOUT_EQUIVALENT.get(g.name, "")) for g in readout_generated(root)]
    return READOUT + (made if generate else [])
