"""Answers as students write them, for each exercise: the chunk's rewrites that compute the same
function, and each classic mistake the checker names (shadelab.teach.samples), each an edit of
the chapter's chunk glsl/chunks/NAME.glsl. The class benchmark (shadelab.teach.classbench) builds
its class from them, with the answers no mistake explains, the compile errors, the GLSL ES
errors and the loops below.

    answer(name, edits)   the chunk with each (old, new) replaced
"""

from __future__ import annotations

from pathlib import Path

from shadelab import shaders
from shadelab.teach.samples import GOURAUD_SHADING_EDITS

LAMBERT = "return max(dot(N, L), 0.0);"
AMB = "return Ka * Ia;"
DIST = "return k.x + k.y * dist + k.z * dist * dist;"
GUARD = "    if (dot(N, L) <= 0.0)\n        return 0.0;\n"
H = "vec3 H = normalize(L + V);"
NDOTH = "float NdotH = max(dot(N, H), 0.0);"
POW_B = "return n == 0.0 ? 1.0 : pow(NdotH, n);"
R = "vec3 R = reflect(-L, N);"
RDOTV = "float RdotV = max(dot(R, V), 0.0);"
POW_P = "return n == 0.0 ? 1.0 : pow(RdotV, n);"
BL_L = "L = normalize(VP);"
BL_V = "vec3 V = local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);"
BL_I = "           + (1.0 / d) * (ambient(Ka.rgb, light0.Ia) + Id + Ks * light0.Is * highlight);"
BL_IA = "    vec3 I = Ke + ambient(Ka.rgb, Ia_model)"
BL_RET = "return clamp(vec4(I, Kd.a), 0.0, 1.0);"
BL_H = "float highlight = specular_model == PHONG ? specular_phong(N, L, V, n) : specular_blinn(N, L, V, n);"
BL_D = "d = distance_factor(light0.k, length(VP));"
PS = "return light0_color(v_P, normalize(v_N));"
GS_V = "v_color = light0_color(P, N);"
GS_F = "return v_color;"
SM = "return PdotL * mat4(1.0) - outerProduct(light, plane);"
SM_DOT = "float PdotL = dot(plane, light);"


def _listing(order: str) -> str:
    """The chapter's myShadowMatrix typed into one mat4(...): its 16 entries shadowMat[i][j] =
    (i == j ? dot : 0) - light[j] ground[i], with i the outer index ("ij") or j ("ji")."""
    xyzw = "xyzw"
    pairs = [(i, j) if order == "ij" else (j, i) for i in range(4) for j in range(4)]
    entries = [f"{'PdotL' if i == j else '0.0'} - light.{xyzw[j]} * plane.{xyzw[i]}" for i, j in pairs]
    return "return mat4(" + ",\n                ".join(entries) + ");"


MISTAKES = [
    ("lambert", "no_guard", [(LAMBERT, "return dot(N, L);")]),
    ("lambert", "abs", [(LAMBERT, "return abs(dot(N, L));")]),
    ("lambert", "flipped", [(LAMBERT, "return max(dot(N, -L), 0.0);")]),
    ("lambert", "flipped", [(LAMBERT, "vec3 toLight = -L;  // from the light to the point\n"
                                      "    return max(dot(N, toLight), 0.0);")]),
    ("lambert", "flipped", [(LAMBERT, "return max(dot(-N, L), 0.0);")]),
    ("lambert", "min", [(LAMBERT, "return min(dot(N, L), 0.0);")]),
    ("lambert", "half_lambert", [(LAMBERT, "return 0.5 * dot(N, L) + 0.5;")]),
    ("lambert", "step", [(LAMBERT, "return dot(N, L) > 0.0 ? 1.0 : 0.0;")]),
    ("ambient", "ka_only", [(AMB, "return Ka;")]),
    ("ambient", "ia_only", [(AMB, "return Ia;")]),
    ("ambient", "added", [(AMB, "return Ka + Ia;")]),
    ("ambient", "dot", [(AMB, "return vec3(dot(Ka, Ia));")]),
    ("ambient", "model_ambient", [(AMB, "return Ka * Ia_model;")]),
    ("ambient", "light_ambient", [(AMB, "return Ka * light0.Ia;")]),
    ("distance_factor", "reciprocal", [(DIST, "return 1.0 / (k.x + k.y * dist + k.z * dist * dist);")]),
    ("distance_factor", "kq_dist", [(DIST, "return k.x + k.y * dist + k.z * dist;")]),
    ("distance_factor", "k_order", [(DIST, "return k.z + k.y * dist + k.x * dist * dist;")]),
    ("distance_factor", "no_linear", [(DIST, "return k.x + k.z * dist * dist;")]),
    ("specular_blinn", "no_guard", [(GUARD, "")]),
    ("specular_blinn", "unnormalised_H", [(H, "vec3 H = L + V;")]),
    ("specular_blinn", "flipped_V", [(H, "vec3 H = normalize(L - V);")]),
    ("specular_blinn", "phong", [(H, "vec3 H = reflect(-L, N);"), (NDOTH, "float NdotH = max(dot(H, V), 0.0);")]),
    ("specular_blinn", "flipped_L", [(GUARD, "    if (dot(N, -L) <= 0.0)\n        return 0.0;\n"),
                                     (H, "vec3 H = normalize(V - L);")]),
    ("specular_blinn", "flipped_N", [(GUARD, "    vec3 Nin = -N;\n    if (dot(Nin, L) <= 0.0)\n        return 0.0;\n"),
                                     (NDOTH, "float NdotH = max(dot(Nin, H), 0.0);")]),
    ("specular_blinn", "swapped_pow", [(POW_B, "return n == 0.0 ? 1.0 : pow(n, NdotH);")]),
    ("specular_blinn", "pow00", [(POW_B, "return pow(NdotH, n);")]),
    ("specular_blinn", "pow_negative", [(NDOTH, "float NdotH = dot(N, H);")]),
    ("specular_phong", "no_guard", [(GUARD, "")]),
    ("specular_phong", "reflect_sign", [(R, "vec3 R = reflect(L, N);")]),
    ("specular_phong", "reflect_sign", [(RDOTV, "float RdotV = max(dot(R, -V), 0.0);")]),
    ("specular_phong", "blinn", [(R, "vec3 R = normalize(L + V);"), (RDOTV, "float RdotV = max(dot(N, R), 0.0);")]),
    ("specular_phong", "flipped_L", [(GUARD, "    vec3 toLight = -L;\n    if (dot(N, toLight) <= 0.0)\n"
                                             "        return 0.0;\n"), (R, "vec3 R = reflect(-toLight, N);")]),
    ("specular_phong", "flipped_N", [(GUARD, "    if (dot(-N, L) <= 0.0)\n        return 0.0;\n"),
                                     (R, "vec3 R = reflect(-L, -N);")]),
    ("specular_phong", "swapped_pow", [(POW_P, "return n == 0.0 ? 1.0 : pow(n, RdotV);")]),
    ("specular_phong", "pow00", [(POW_P, "return pow(RdotV, n);")]),
    ("specular_phong", "pow_negative", [(RDOTV, "float RdotV = dot(R, V);")]),
    ("basic_lighting", "no_clamp", [(BL_RET, "return vec4(I, Kd.a);")]),
    ("basic_lighting", "d_on_all", [(BL_IA, "    vec3 I = (Ke + ambient(Ka.rgb, Ia_model)) / d")]),
    ("basic_lighting", "no_model_ambient", [(BL_IA, "    vec3 I = Ke")]),
    ("basic_lighting", "no_light_ambient", [("(1.0 / d) * (ambient(Ka.rgb, light0.Ia) + ", "(1.0 / d) * (")]),
    ("basic_lighting", "blinn_only", [(BL_H, "float highlight = specular_blinn(N, L, V, n);")]),
    ("basic_lighting", "infinite_viewer", [(BL_V, "vec3 V = vec3(0.0, 0.0, 1.0);")]),
    ("basic_lighting", "unnormalised_L", [(BL_L, "L = VP;")]),
    ("basic_lighting", "d_multiplies", [(BL_I, BL_I.replace("+ (1.0 / d) * (", "+ d * ("))]),
    ("basic_lighting", "flipped_L", [(BL_L, "L = normalize(P - light0.position.xyz / light0.position.w);"),
                                     ("L = normalize(light0.position.xyz);", "L = -normalize(light0.position.xyz);")]),
    ("basic_lighting", "flipped_V", [(BL_V, "vec3 V = local_viewer ? normalize(P) : vec3(0.0, 0.0, -1.0);")]),
    ("basic_lighting", "position_as_direction", [(BL_L, "L = normalize(light0.position.xyz);")]),
    ("basic_lighting", "alpha_one", [(BL_RET, "return clamp(vec4(I, 1.0), 0.0, 1.0);")]),
    ("basic_lighting", "clamp_light_only", [(BL_IA, "    vec3 I = Ke + ambient(Ka.rgb, Ia_model) + clamp("),
                                            (BL_I, BL_I.replace("+ (1.0 / d) * (", "(").replace(
                                                "highlight);", "highlight) / d, 0.0, 1.0);")),
                                            (BL_RET, "return vec4(I, Kd.a);")]),
    ("shadow_matrix", "transpose", [(SM, "return PdotL * mat4(1.0) - outerProduct(plane, light);")]),
    ("shadow_matrix", "transpose", [(SM, _listing("ji"))]),
    ("shadow_matrix", "sign", [(SM, "return outerProduct(light, plane) - PdotL * mat4(1.0);")]),
    ("shadow_matrix", "plus", [(SM, "return PdotL * mat4(1.0) + outerProduct(light, plane);")]),
    ("shadow_matrix", "no_w", [(SM_DOT, "float PdotL = dot(plane.xyz, light.xyz);")]),
    ("shadow_matrix", "point_light", [(SM_DOT, "vec4 L = vec4(light.xyz, 1.0);\n    float PdotL = dot(plane, L);"),
                                      (SM, "return PdotL * mat4(1.0) - outerProduct(L, plane);")]),
    ("shadow_matrix", "no_dot", [(SM, "return mat4(1.0) - outerProduct(light, plane);")]),
    *[("gouraud_shading", m, list(edits)) for m, edits in GOURAUD_SHADING_EDITS],
    ("gouraud_shading", "per_fragment", [("out vec4 v_color;", "out vec3 v_P;\nout vec3 v_N;"),
                                         (GS_V, "v_P = P;\n    v_N = N;"),
                                         ("in vec4 v_color;", "in vec3 v_P;\nin vec3 v_N;"),
                                         (GS_F, "vec3 N = v_N / length(v_N);\n    return light0_color(v_P, N);")]),
    ("gouraud_shading", "flat", [("out vec4 v_color;", "flat out vec4 v_color;"),
                                 ("in vec4 v_color;", "flat in vec4 v_color;"),
                                 (GS_F, "vec4 I = v_color;\n    return I;")]),
    ("phong_shading", "unnormalised_N", [(PS, "return light0_color(v_P, v_N);")]),
    ("phong_shading", "object_space", [("v_P = P;", "v_P = in_P;"), ("v_N = N;", "v_N = in_N;")]),
]

# (exercise, [(old, new), ...]): rewrites that compute the same function
EQUIVALENT = [
    ("lambert", [(LAMBERT, "return clamp(dot(N, L), 0.0, 1.0);")]),
    ("lambert", [(LAMBERT, "return max(0.0, dot(L, N));")]),
    ("lambert", [(LAMBERT, "float NdotL = dot(N, L);\n    if (NdotL < 0.0)\n        NdotL = 0.0;\n"
                           "    return NdotL;")]),
    ("lambert", [(LAMBERT, "float c = dot(L, N);\n    return 0.5 * (c + abs(c));")]),
    ("lambert", [(LAMBERT, "return N.x * L.x + N.y * L.y + N.z * L.z > 0.0 ? N.x * L.x + N.y * L.y + N.z * L.z "
                           ": 0.0;")]),
    ("lambert", [(LAMBERT, "return max(-dot(-N, L), 0.);")]),
    ("ambient", [(AMB, "return Ia * Ka;")]),
    ("ambient", [(AMB, "return vec3(Ka.r * Ia.r, Ka.g * Ia.g, Ka.b * Ia.b);")]),
    ("ambient", [(AMB, "vec3 I = Ka;\n    I *= Ia;\n    return I;")]),
    ("ambient", [(AMB, "return vec3(Ka.x * Ia.x, Ka.yz * Ia.yz);")]),
    ("ambient", [(AMB, "return matrixCompMult(mat3(Ka, Ka, Ka), mat3(Ia, Ia, Ia))[0];")]),
    ("ambient", [(AMB, "vec3 Ia_ = Ia;  // the intensity passed in, whichever it is\n    return Ka * Ia_;")]),
    ("distance_factor", [(DIST, "return dot(k, vec3(1.0, dist, dist * dist));")]),
    ("distance_factor", [(DIST, "float a = k.x + k.y * dist + k.z * dist * dist;\n    return a;")]),
    ("distance_factor", [(DIST, "return k[0] + dist * (k[1] + k[2] * dist);")]),
    ("distance_factor", [(DIST, "return k.x + k.y * dist + k.z * pow(dist, 2.0);")]),
    ("distance_factor", [(DIST, "float kc = k.x, kl = k.y, kq = k.z;\n"
                                "    return kc + kl * dist + kq * dist * dist;")]),
    ("distance_factor", [(DIST, "return k.z * dist * dist + k.y * dist + k.x;")]),
    ("specular_blinn", [(H, "vec3 H = (L + V) / length(L + V);")]),
    ("specular_blinn", [(H, "vec3 H = (L + V) * inversesqrt(dot(L + V, L + V));"),
                        (POW_B, "return n > 0.0 ? exp(n * log(NdotH)) : 1.0;")]),
    ("specular_blinn", [(NDOTH, "float NdotH = clamp(dot(H, N), 0.0, 1.0);")]),
    ("specular_blinn", [(GUARD, "    if (!(dot(L, N) > 0.0)) { return 0.0; }\n")]),
    ("specular_blinn", [(POW_B, "if (n == 0.0)\n        return 1.0;\n    return pow(NdotH, n);")]),
    ("specular_blinn", [(GUARD, ""), (POW_B, "float f = dot(N, L) > 0.0 ? 1.0 : 0.0;\n"
                                            "    return f * (n == 0.0 ? 1.0 : pow(NdotH, n));")]),
    ("specular_phong", [(R, "vec3 R = 2.0 * dot(N, L) * N - L;")]),
    ("specular_phong", [(R, "vec3 R = -reflect(L, N);")]),
    ("specular_phong", [(R, "vec3 R = reflect(-V, N);"), (RDOTV, "float RdotV = max(dot(R, L), 0.0);")]),
    ("specular_phong", [(RDOTV, "float RdotV = clamp(dot(V, R), 0.0, 1.0);")]),
    ("specular_phong", [(POW_P, "if (n == 0.0)\n        return 1.0;\n    return pow(RdotV, n);")]),
    ("specular_phong", [(GUARD, "    float NdotL = dot(N, L);\n    if (NdotL <= 0.0)\n        return 0.0;\n"),
                        (R, "vec3 R = 2.0 * NdotL * N - L;")]),
    ("basic_lighting", [(BL_IA, "    vec3 diffuse = Kd.rgb * light0.Ii * max(dot(N, L), 0.0);\n"
                                "    vec3 specular = Ks * light0.Is * highlight;\n"
                                "    vec3 I = (Ka.rgb * light0.Ia + diffuse + specular) / d + Ka.rgb * Ia_model + Ke;\n"
                                "    vec3 unused = Ke"),
                        ]),
    ("basic_lighting", [(BL_RET, "return vec4(clamp(I, 0.0, 1.0), Kd.a);")]),
    ("basic_lighting", [(BL_RET, "return vec4(min(max(I, vec3(0.0)), vec3(1.0)), clamp(Kd.a, 0.0, 1.0));")]),
    ("basic_lighting", [(BL_V, "vec3 V = vec3(0.0, 0.0, 1.0);\n    if (local_viewer)\n        V = -normalize(P);")]),
    ("basic_lighting", [(BL_L, "L = VP / length(VP);"), (BL_D, "d = light0.k.x + light0.k.y * length(VP) "
                                                              "+ light0.k.z * dot(VP, VP);")]),
    ("basic_lighting", [(BL_H, "float highlight = specular_blinn(N, L, V, n);\n"
                               "    if (specular_model == PHONG)\n        highlight = specular_phong(N, L, V, n);")]),
    ("gouraud_shading", [(GS_V, "vec4 I = light0_color(P, N);\n    v_color = I;")]),
    ("gouraud_shading", [(GS_F, "vec4 I = v_color;\n    return I;")]),
    ("gouraud_shading", [(GS_F, "return v_color.rgba;")]),
    ("gouraud_shading", [(GS_F, "return vec4(v_color.rgb, v_color.a);")]),
    ("gouraud_shading", [(GS_V, "v_color = clamp(light0_color(P, N), 0.0, 1.0);")]),
    ("gouraud_shading", [("out vec4 v_color;", "smooth out vec4 v_color;"),
                         ("in vec4 v_color;", "smooth in vec4 v_color;")]),
    ("shadow_matrix", [(SM, _listing("ij"))]),
    ("shadow_matrix", [(SM, "mat4 M;\n    for (int c = 0; c < 4; c++)\n        for (int r = 0; r < 4; r++)\n"
                            "            M[c][r] = (r == c ? PdotL : 0.0) - light[r] * plane[c];\n    return M;")]),
    ("shadow_matrix", [(SM, "return mat4(PdotL) - outerProduct(light, plane);")]),
    ("shadow_matrix", [(SM, "return transpose(PdotL * mat4(1.0) - outerProduct(plane, light));")]),
    ("shadow_matrix", [(SM_DOT, "float PdotL = plane.x * light.x + plane.y * light.y + plane.z * light.z "
                                "+ plane.w * light.w;")]),
    ("shadow_matrix", [(SM, "mat4 LP = outerProduct(light, plane);\n    return -(LP - PdotL * mat4(1.0));")]),
    ("phong_shading", [(PS,
                        "vec3 N = v_N / length(v_N);\n    return light0_color(v_P, N);")]),
    ("phong_shading", [(PS,
                        "return light0_color(v_P, v_N * inversesqrt(dot(v_N, v_N)));")]),
    ("phong_shading", [(PS,
                        "vec3 N = normalize(v_N);\n    vec4 I = light0_color(v_P, N);\n    return I;")]),
    ("phong_shading", [(PS,
                        "return light0_color(v_P, normalize(2.0 * v_N));")]),
    ("phong_shading", [("v_P = P;", "v_P = vec3(P);")]),
    ("phong_shading", [(PS,
                        "return light0_color(v_P, normalize(v_N)).rgba;")]),
]

# Each exercise's one line a student completes last: where the edits below cut in.
ANCHOR = {"lambert": LAMBERT, "ambient": AMB, "distance_factor": DIST, "specular_blinn": POW_B, "specular_phong": POW_P,
          "basic_lighting": BL_RET, "phong_shading": PS,
          "gouraud_shading": GS_F, "shadow_matrix": SM}

# (exercise, [(old, new), ...]): wrong answers no known mistake explains
UNEXPLAINED = [
    ("lambert", [(LAMBERT, "return 0.5 * max(dot(N, L), 0.0);")]),
    ("ambient", [(AMB, "return 0.5 * Ka * Ia;")]),
    ("distance_factor", [(DIST, "return k.x + 2.0 * k.y * dist + k.z * dist * dist;")]),
    ("specular_blinn", [(POW_B, "return n == 0.0 ? 1.0 : 0.5 * pow(NdotH, n);")]),
    ("specular_phong", [(POW_P, "return n == 0.0 ? 1.0 : 0.5 * pow(RdotV, n);")]),
    ("basic_lighting", [(BL_RET, "return clamp(vec4(0.5 * I, Kd.a), 0.0, 1.0);")]),
    ("phong_shading", [(PS, "return 0.5 * light0_color(v_P, normalize(v_N));")]),
    ("gouraud_shading", [(GS_F, "return 0.5 * v_color;")]),
    ("shadow_matrix", [(SM, "return PdotL * mat4(1.0) - 0.5 * outerProduct(light, plane);")]),
]


def compile_error(name: str) -> list:
    """The anchor's line without its semicolon: no compiler takes it."""
    return [(ANCHOR[name], ANCHOR[name][:-1])]


def es_error(name: str) -> list:
    """An int initialising a float: GLSL 3.30 converts it (GLSL 4.60 4.1.10), GLSL ES 3.00 has no
    implicit conversions (GLSL ES 3.00 4.1.10), so only WebGL2 refuses it."""
    return [(ANCHOR[name], "float unused = 1;\n    " + ANCHOR[name])]


LOOPS = ("lambert", "distance_factor")     # the exercises whose answer can be a loop that never ends


def loop(name: str) -> list:
    """A loop that never ends, its result used so no compiler removes it, and each turn costly:
    llvmpipe ends a loop after 65535 iterations (Mesa's gallivm/lp_bld_limits.h,
    LP_MAX_TGSI_LOOP_ITERATIONS), so a cheap one ends and only gives a wrong value, while this one
    still runs far past any time limit once the renders run it for every pixel."""
    return [(ANCHOR[name], "float x = 0.0;\n    for (int i = 0; i >= 0; i++) {\n"
                           "        x += sin(x) * cos(x) + exp(-abs(x)) * log(2.0 + abs(x)) + sqrt(abs(x)) "
                           "+ atan(x, 1.0 + abs(x)) + tan(x) * exp2(-abs(x));\n    }\n    return x;")]


def answer(name: str, edits: list) -> str:
    """glsl/chunks/NAME.glsl with each (old, new) of `edits` replaced; an `old` the chunk lacks is
    a ValueError."""
    text = (Path(shaders.glsl_dir()) / "chunks" / f"{name}.glsl").read_text(encoding="utf-8")
    for old, new in edits:
        if old not in text:
            raise ValueError(f"{name}: no {old!r} in the chunk")
        text = text.replace(old, new)
    return text
