"""The shader programs, NumPy side: each one the twin of a GLSL program in glsl/ (keyed as
shaders.PROGRAMS), a vertex shader run in the spine's stage 1 and a fragment shader in stage 9.

A vertex shader takes (frame, draw) and returns the varyings (V, k) of every vertex; a fragment
shader takes (frame, draw, varyings (F, k) at the fragments) and returns RGBA (F, 4). Every
product and sum is taken in the order and precision the GLSL takes it (float32, column-major
matrices, summed left to right), so that the same frame gives llvmpipe's bits.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shadelab.maths import glmath
from shadelab.maths.lighting import light0_color, normalize

if TYPE_CHECKING:
    from shadelab.frame import Draw, Frame

f32 = np.float32


def transform_vertices(M: np.ndarray, P: np.ndarray) -> np.ndarray:
    """M * vec4(P, 1) for every vertex, summed as a shader sums it.

    Parameters
    ----------
    M : (4, 4) matrix, rounded to float32.
    P : (V, 3) positions.

    Returns
    -------
    (V, 4) float32: ((M0 x + M1 y) + M2 z) + M3 with M0..M3 the columns of M, one component at a
    time (column-major).
    """
    M = np.asarray(M, f32)
    x, y, z = (np.asarray(P[:, i], f32) for i in range(3))
    out = np.empty((len(x), 4), f32, order="F")
    for row in range(4):
        out[:, row] = ((x * M[row, 0] + y * M[row, 1]) + z * M[row, 2]) + M[row, 3]
    return out


def lighting_normals(draw: Draw) -> np.ndarray:
    """(V, 3) eye-space normals: normal_matrix * N in float32, as float64.

    The inverse transpose of the modelview, with no renormalising (GL_NORMALIZE is off). Lines
    and arrowheads have no normals of their own and use the current normal (GL 2.1 section 2.7).
    A draw that fixed-function GL lights in object space (frame.lighting_space: a directional
    light, the infinite viewer, a rotation) keeps its normals as they are.
    """
    N = draw.mesh.normals if draw.current_normal is None else np.asarray(draw.current_normal)[None, :]
    N = np.broadcast_to(np.asarray(N, f32), (len(draw.mesh.positions), 3))
    if draw.light_space == "object":
        return N.astype(np.float64)
    M = draw.normal_matrix if draw.normal_matrix is not None else glmath.normal_matrix(draw.modelview)
    out = np.empty((len(N), 3), np.float64, order="F")
    for row in range(3):                                # column by column, as the shader sums it
        out[:, row] = (N[:, 0] * M[row, 0] + N[:, 1] * M[row, 1]) + N[:, 2] * M[row, 2]
    return out


def eye_positions(draw: Draw) -> np.ndarray:
    """(V, 3) eye-space positions MV * vec4(P, 1), float32 values as float64."""
    return transform_vertices(draw.modelview, draw.mesh.positions)[:, :3].astype(np.float64)


# ------------------------------------------------------------------ vertex shaders

def lit_vertices(frame: Frame, draw: Draw) -> np.ndarray:
    """glsl/gouraud.vert and glsl/flat.vert: 5.3, the lighting model at every vertex.

    Returns (V, 4) RGBA, clamped per vertex as fixed-function GL clamps it.
    """
    return light0_color(eye_positions(draw), lighting_normals(draw), draw.light0,  # @eq 5.3 light each vertex
                        draw.material, frame.Ia_model, frame.local_viewer, frame.specular_model,
                        mesa_shininess0_quirk=True)    # per vertex = fixed-function GL


def eye_position_and_normal(frame: Frame, draw: Draw) -> np.ndarray:
    """glsl/phong.vert: 5.4 hands the eye-space position and normal on, (V, 6)."""
    return np.concatenate([eye_positions(draw), lighting_normals(draw)], axis=1)


def current_color(frame: Frame, draw: Draw) -> np.ndarray:
    """glsl/unlit.vert and glsl/shadow.vert: lighting disabled, the current colour, (V, 4)."""
    return np.array(np.broadcast_to(np.asarray(draw.color, np.float64), (len(draw.mesh.positions), 4)))


def clip_distances(draw: Draw) -> np.ndarray:
    """glsl/chunks/clip_plane.glsl: gl_ClipDistance[0] = dot(clip_plane, vec4(P, 1)).

    Returns (V,) float32, in the object space of the caster (before the shadow matrix).
    """
    plane = np.asarray(draw.clip_plane.plane, f32)         # (a, b, c, d) of a x + b y + c z + d = 0
    P = np.asarray(draw.mesh.positions, f32)
    return ((P[:, 0] * plane[0] + P[:, 1] * plane[1]) + P[:, 2] * plane[2]) + plane[3]


# ------------------------------------------------------------------ fragment shaders

def interpolated_color(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """glsl/gouraud.frag, glsl/flat.frag, glsl/unlit.frag, glsl/shadow.frag: the interpolated
    (or flat) colour, (F, 4)."""
    return varyings[:, :4]


def lit_fragments(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """glsl/phong.frag: 5.4 renormalises the interpolated normal and lights the fragment, (F, 4)."""
    varyings = np.asfortranarray(varyings)     # column by column: each step runs along the fragments
    P, N = varyings[:, :3], normalize(varyings[:, 3:6])  # @eq 5.4 the interpolated normal, unit again
    return light0_color(P, N, draw.light0, draw.material, frame.Ia_model,
                        frame.local_viewer, frame.specular_model)


def lit_fragments_unnormalised(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """glsl/phong_unnormalised.frag: 5.4 without the renormalisation (a debug program), (F, 4)."""
    P, N = varyings[:, :3], varyings[:, 3:6]
    return light0_color(P, N, draw.light0, draw.material, frame.Ia_model,
                        frame.local_viewer, frame.specular_model)


@dataclass(frozen=True)
class Program:
    vert: Callable          # (frame, draw) -> the varyings of each vertex
    frag: Callable          # (frame, draw, varyings at fragments) -> RGBA
    flat: bool = False      # GL_FLAT: the provoking vertex's varyings for the whole primitive


# keyed as shaders.PROGRAMS: the NumPy side of each GLSL program
PROGRAMS = {
    "gouraud": Program(lit_vertices, interpolated_color),
    "phong": Program(eye_position_and_normal, lit_fragments),
    "phong_unnormalised": Program(eye_position_and_normal, lit_fragments_unnormalised),
    "flat": Program(lit_vertices, interpolated_color, flat=True),
    "unlit": Program(current_color, interpolated_color),
    "shadow": Program(current_color, interpolated_color),
}
