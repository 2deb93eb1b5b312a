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
