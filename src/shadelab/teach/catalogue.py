"""The exercises of `shadelab exercise`: one per chunk a student writes, in the chapter's order.

Each names the chunk it replaces (glsl/chunks/NAME.glsl), the chapter's section, what each of its
functions computes (the stub's TODO, shadelab.teach.stubs), the requests the check renders it
with, and the formula and its why in two lines (the student report and the playground's lessons).
"""

from __future__ import annotations

from dataclasses import dataclass

from shadelab.errors import UsageError

DEFAULT_DIR = "exercises"      # where `start` writes and `check` reads, when DIR is not given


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
    Exercise("ambient", "5.1.2", "the ambient term Ka Ia, per RGB channel",
             {"ambient": "5.1.2 ambient light, I = Ia Ka + Ii Kd (L.N): return the ambient term Ka Ia for each RGB "
                         "channel, the reflection coefficient Ka times the intensity Ia passed in (light0_color passes "
                         "the light model's Ia_model once and light0.Ia once)."},
             (("sphere", {"shading": "gouraud"}), ("shadow", {"shading": "gouraud"}),
              ("specular", {"shading": "phong"})),
             "Ka Ia, per RGB channel (Ka * Ia)",
             ("Light bounced many times around a scene reaches every face from everywhere; the chapter takes it as "
              "one constant intensity Ia, so that no face is wholly dark.",
              "A surface reflects the share Ka of it, channel by channel: a red surface (Ka = (1, 0, 0)) reflects "
              "only the red of a white ambient light.")),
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
    Exercise("gouraud_shading", "5.3", "Gouraud shading: light each vertex, interpolate the colour",
             {"shade_vertex": "5.3 Gouraud shading: light the vertex, v_color = light0_color(P, N) with its "
                              "eye-space position P and normal N; the rasteriser interpolates v_color over the "
                              "polygon.",
              "shade_fragment": "5.3 each pixel takes the interpolated intensity: return v_color."},
             (("sphere", {"shading": "gouraud"}), ("shadow", {"shading": "gouraud"}),
              ("specular", {"shading": "gouraud"})),
             "v_color = light0_color(P, N) in shade_vertex; return v_color in shade_fragment",
             ("Gouraud shading applies the lighting model at each vertex only, then interpolates the vertices' "
              "intensities linearly over the polygon: I_a = t I_1 + (1 - t) I_2 along each edge and scanline.",
              "The colour, not the normal, is interpolated: cheap, smooth across shared vertices, but a highlight "
              "between vertices is lost or smeared (5.4 lights every pixel instead).")),
    Exercise("shadow_matrix", "5", "the shadow demo's myShadowMatrix, M = (P.L) I - L P^T (the chapter's OpenGL "
             "example)",
             {"shadow_matrix": "the shadow demo's myShadowMatrix (chapter 5's OpenGL example): return the matrix "
                               "M = (P.L) I - L P^T that flattens a vertex onto the plane P = (a, b, c, d) along the "
                               "ray from the light L = (x, y, z, w), P.L over all four components (w = 0: a "
                               "directional light); the chapter's shadowMat[col][row] is M column after column, as a "
                               "GLSL mat4."},
             (("shadow", {}), ("shadow", {"light_position": (-3.0, 6.0, 2.0, 1.0)}),
              ("shadow", {"light_position": (1.0, 2.0, 1.5, 0.0)})),
             "M = (P.L) I - L P^T, P.L = dot(plane, light)",
             ("A point X goes to where the ray from the light through X meets the plane: M X = (P.L) X - (P.X) L, "
              "and a point on the plane (P.X = 0) stays where it is.",
              "The chapter multiplies M onto the modelview and draws the sphere again, unlit and black: the "
              "flattened sphere is its shadow on the floor.")),
    Exercise("phong_shading", "5.4", "move the lighting from the vertex to the fragment shader (Gouraud -> Phong)",
             {}, (("sphere", {"shading": "phong"}), ("shadow", {"shading": "phong"}),
                  ("specular", {"shading": "phong"})),
             "light0_color(v_P, normalize(v_N)) in shade_fragment",
             ("Gouraud shading lights the vertices and interpolates colours, so a highlight between vertices is "
              "lost or smeared.",
              "Phong shading interpolates the normal and lights every fragment; the interpolated normal is "
              "shorter than 1, so normalize it.")),
)}


def exercise(name: str) -> Exercise:
    if name not in EXERCISES:
        raise UsageError(f"no exercise {name!r} (shadelab exercise list: {', '.join(EXERCISES)})")
    return EXERCISES[name]
