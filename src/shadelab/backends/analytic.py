"""The analytic truth: a ray cast through every pixel centre of the exact scene.

No tessellation and no rasteriser: the sphere is the sphere |P| = r and the floor is the plane
y = floor_height, both intersected exactly at each pixel centre; the normal is the exact one
(P / r on the sphere, +y on the floor); the lighting equation (5.1-5.2, shadelab.maths.lighting, the
float64 twin of glsl/chunks/basic_lighting.glsl) is evaluated at every hit, which is what
Phong shading (5.4) approximates and Gouraud shading (5.3) approximates less well.

The planar shadow is what the chapter's shadow pass shows, found as a ray test: a point Q of
the plane lifted by shadow_lift is black when the segment from Q to the light meets the
sphere (the set of such Q is exactly the sphere flattened by myShadowMatrix while the sphere
lies above the plane; for one through the plane it is the part above it, --shadow-clip). Like the
chapter's pass it is opaque (no blending), depth-tested against what is already drawn, and
computed in the rotated model frame with the light's untransformed coordinates.

The draws are composed in frame order with a depth test (GL_LEQUAL), as GL composes them.
Each draw is cast as the exact shape it stands for (frame.Sphere, Floor, Shadow); a frame with
a draw that has none (the axes' lines and arrowheads) is refused (render with --no-axes).

Image rows are top first; pixel (i, j) of GL's window (y up) has its centre at (i + 0.5, j + 0.5).
"""

from __future__ import annotations

import numpy as np

from shadelab.backends import Image, refuse_fragment_state
from shadelab.errors import UsageError
from shadelab.frame import Draw, Floor, Frame, PolygonMesh, Shadow, Sphere
from shadelab.maths.lighting import light0_color, normalize

CHUNK = 1 << 18   # pixels cast at once: bounds memory at 2048x2048 and above


class AnalyticBackend:
    name = "analytic"

    def __init__(self, platform: str = "egl"):
        self.platform = platform   # no GL: the platform is accepted and unused

    def render(self, frame: Frame, float_target: bool = False) -> Image:
        if any(isinstance(d.shape, PolygonMesh) or isinstance(getattr(d.shape, "caster", None), PolygonMesh)
               for d in frame.draws):
            raise UsageError("the analytic backend ray-casts exact spheres and planes and a mesh has no exact "
                             "form: render it with --backend gl, legacy, numpy or pyrender")
        # no depth buffer to fight (depth bits, offset), and its shadow is the clipped one already
        refuse_fragment_state(frame, "analytic", clip=False)
        refused = [d.name for d in frame.draws if d.shape is None]
        if refused:
            raise UsageError(f"the analytic backend ray-casts spheres, the floor and its shadow only, "
                             f"not the {' and '.join(dict.fromkeys(refused))}: render with --no-axes")
        W, H = frame.width, frame.height
        rgba = np.empty((H * W, 4))
        depth = np.empty(H * W)
        # Stage 1: one eye-space ray per pixel centre, bottom row first as GL counts rows.
        i, j = np.meshgrid(np.arange(W), np.arange(H))
        x_ndc = (i.ravel() + 0.5) * (2.0 / W) - 1.0
        y_ndc = (j.ravel() + 0.5) * (2.0 / H) - 1.0
        inv_projection = np.linalg.inv(frame.projection.astype(np.float64))
        for start in range(0, H * W, CHUNK):
            s = slice(start, start + CHUNK)
            D = eye_rays(inv_projection, x_ndc[s], y_ndc[s])
            rgba[s], depth[s] = self._shade(frame, D)
        rgba = rgba.reshape(H, W, 4)[::-1]
        depth = depth.reshape(H, W)[::-1]
        if not float_target:   # the 8-bit framebuffer: clip(round_half_even(c * 255)) as llvmpipe
            rgba = np.clip(np.rint(rgba * 255.0), 0, 255) / 255.0
        return Image(np.ascontiguousarray(rgba, np.float32), 32 if float_target else 8,
                     np.ascontiguousarray(depth, np.float32))

    def _shade(self, frame: Frame, D: np.ndarray):
        """Colour and window depth of the rays D (eye-space directions from the eye at 0)."""
        n = len(D)
        color = np.broadcast_to(np.asarray(frame.clear_color, np.float64), (n, 4)).copy()
        zbuf = np.ones(n)                                   # glClearDepth(1)
        for d in frame.draws:                               # Stage 2: each draw, in GL's order
            t, N_obj = intersect(frame, d, D)
            hit = np.isfinite(t)
            P = np.where(hit, t, 0.0)[:, None] * D           # eye-space hit points
            z = np.full(n, np.inf)
            z[hit] = window_depth(frame.projection, P[hit])
            passed = hit & (z >= 0.0) & (z <= 1.0) & (z <= zbuf)   # near/far clip, GL_LEQUAL
            if not passed.any():
                continue
            zbuf[passed] = z[passed]
            color[passed] = surface_color(frame, d, P[passed], N_obj[passed] if N_obj is not None else None)
        return color, zbuf


# ------------------------------------------------------------------------------ stages

def eye_rays(inv_projection: np.ndarray, x_ndc: np.ndarray, y_ndc: np.ndarray) -> np.ndarray:
    """Directions from the eye through the pixel centres: unproject a near-plane point."""
    ndc = np.stack([x_ndc, y_ndc, -np.ones_like(x_ndc), np.ones_like(x_ndc)], 1)
    p = ndc @ inv_projection.T
    return p[:, :3] / p[:, 3:4]


def window_depth(projection: np.ndarray, P: np.ndarray) -> np.ndarray:
    """z_w = 0.5 z_ndc + 0.5 of eye-space points (depth range [0, 1])."""
    M = projection.astype(np.float64)
    clip = P @ M[:3, :3].T + M[:3, 3]
    w = P @ M[3, :3] + M[3, 3]
    return 0.5 * clip[:, 2] / w + 0.5


def model_frame(d: Draw) -> np.ndarray:
    """The modelview whose object space holds the draw's exact shape. The shadow's own
    modelview ends in the (singular) shadow matrix, so its exact shape lives in the frame
    before it (Shadow.caster_modelview)."""
    return d.shape.caster_modelview if isinstance(d.shape, Shadow) else d.modelview


def to_object(modelview: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rays in object space: origin O (the eye) and directions, float64."""
    inv_mv = np.linalg.inv(modelview.astype(np.float64))
    O = inv_mv[:3, 3]
    return O, D @ inv_mv[:3, :3].T


def intersect(frame: Frame, d: Draw, D: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Ray parameter t of the nearest visible hit (eye-space P = t D; inf where none) and, for
    lit draws, the object-space normal there."""
    O, Dobj = to_object(model_frame(d), D)
    shape = d.shape
    if isinstance(shape, Sphere):
        t = ray_sphere(O, Dobj, shape.radius)
        return t, (O + t[:, None] * Dobj) / shape.radius
    if isinstance(shape, Floor):    # the quad spans -size..size in x and z
        t = ray_plane_y(O, Dobj, shape.height)
        Q = O + t[:, None] * Dobj
        inside = (np.abs(Q[:, 0]) <= shape.size) & (np.abs(Q[:, 2]) <= shape.size)
        t = np.where(inside, t, np.inf)
        return t, np.broadcast_to(np.asarray(shape.normal, np.float64), Dobj.shape)
    if isinstance(shape, Shadow):   # the caster flattened onto the plane: a ray test towards the light
        a, b, c, dd = shape.plane
        if (a, b, c) != (0.0, 1.0, 0.0):
            raise UsageError("the analytic backend casts shadows on planes y = h only")
        t = ray_plane_y(O, Dobj, -dd)
        Q = O + t[:, None] * Dobj
        hit = np.isfinite(t)
        t[hit] = np.where(in_shadow(Q[hit], shape.light, shape.caster.radius), t[hit], np.inf)
        return t, None
    raise UsageError(f"the analytic backend has no exact form for the {d.name}")


def ray_sphere(O: np.ndarray, D: np.ndarray, r: float) -> np.ndarray:
    """Nearest t > 0 with |O + t D| = r (the sphere's centre at the origin), inf if none."""
    a = np.einsum("ij,ij->i", D, D)
    b = D @ O
    c = O @ O - r * r
    disc = b * b - a * c
    t = np.full(len(D), np.inf)
    ok = disc >= 0
    root = np.sqrt(disc[ok])
    near = (-b[ok] - root) / a[ok]
    far = (-b[ok] + root) / a[ok]
    t[ok] = np.where(near > 0, near, np.where(far > 0, far, np.inf))   # the eye may be inside
    return t


def ray_plane_y(O: np.ndarray, D: np.ndarray, height: float) -> np.ndarray:
    """t > 0 where O + t D meets the plane y = height, inf if parallel or behind."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (height - O[1]) / D[:, 1]
    return np.where(np.isfinite(t) & (t > 0), t, np.inf)


def in_shadow(Q: np.ndarray, light: tuple | np.ndarray, r: float) -> np.ndarray:
    """Whether the segment from each plane point Q to the light (towards it, for w = 0) meets
    the sphere of radius r at the origin: the points myShadowMatrix covers."""
    light = np.asarray(light, np.float64)
    if light[3] != 0.0:
        toward = light[:3] / light[3] - Q      # segment Q .. light, t in (0, 1)
        t_max = 1.0
    else:
        toward = np.broadcast_to(light[:3], Q.shape)
        t_max = np.inf
    a = np.einsum("ij,ij->i", toward, toward)
    b = np.einsum("ij,ij->i", toward, Q)
    c = np.einsum("ij,ij->i", Q, Q) - r * r
    disc = b * b - a * c
    with np.errstate(invalid="ignore"):
        root = np.sqrt(np.maximum(disc, 0.0))
        t_far = (-b + root) / a
        t_near = (-b - root) / a
    return (disc >= 0) & (t_far > 0) & (t_near < t_max)


def surface_color(frame: Frame, d: Draw, P: np.ndarray, N_obj: np.ndarray | None) -> np.ndarray:
    """The draw's colour at eye-space points P: unlit, or lit per pixel with the exact normal."""
    if not d.lit or N_obj is None:
        return np.broadcast_to(d.color.astype(np.float64), (len(P), 4))
    normal_matrix = np.linalg.inv(d.modelview[:3, :3].astype(np.float64)).T
    N = normalize(N_obj @ normal_matrix.T)              # exact eye-space normal
    return light0_color(P, N, frame.light, d.material, frame.Ia_model,
                        frame.local_viewer, frame.specular_model)
