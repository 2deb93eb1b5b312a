"""The known failure modes a render request falls into, found before rendering: one
`shadelab: warning: MODE-ID: what fails, by how much, what to do` line each (the atlas, `shadelab
atlas`, measures the same modes). Each detector takes the Scene and returns its message or None.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shadelab.scene import Scene

DETECTORS: list[tuple[str, Callable[[Scene], str | None]]] = []


@dataclass(frozen=True)
class Finding:
    mode: str
    message: str

    def line(self) -> str:
        return f"shadelab: warning: {self.mode}: {self.message}"


def detector(mode_id: str) -> Callable:
    def register(fn: Callable[[Scene], str | None]) -> Callable[[Scene], str | None]:
        DETECTORS.append((mode_id, fn))
        return fn
    return register


def findings(s: Scene) -> list[Finding]:
    """Every failure mode the request falls into, in a fixed order."""
    out = []
    for mode_id, fn in DETECTORS:
        msg = fn(s)
        if msg:
            out.append(Finding(mode_id, msg))
    return out


def _shadowed(s: Scene) -> bool:
    return bool(s.shadow and s.lighting and s.floor)


# ---------------------------------------------------------------------- the planar shadow

@detector("shadow-light-height")
def light_height(s: Scene) -> str | None:
    """The light not above the shadowed object's top, or at or below the plane."""
    if not _shadowed(s) or s.light_position[3] == 0:
        return None
    x, y, z, w = s.light_position
    y = y / w
    top = s.sphere_radius
    plane = s.floor_height + s.shadow_lift
    if y <= plane:
        return (f"the light (y = {y:g}) is at or below the shadow's plane (y = {plane:g}): the shadow matrix "
                f"has no shadow to give (rank 1 on the plane, w' < 0 below); raise the light above {top:g}")
    if y <= top:
        return (f"the light (y = {y:g}) is not above the sphere's top (y = {top:g}): the part above it has no "
                f"shadow and its projection (w' <= 0) is only kept out of the picture by clipping; "
                f"raise the light above {top:g}")
    return None


@detector("shadow-directional-plane")
def directional_in_plane(s: Scene) -> str | None:
    """A directional light at or near the plane's direction: P.L ~ 0, the shadow runs to infinity."""
    if not _shadowed(s) or s.light_position[3] != 0:
        return None
    d = np.asarray(s.light_position[:3], float)
    elevation = math.degrees(math.asin(abs(d[1]) / np.linalg.norm(d)))
    if elevation < 5.0:
        return (f"the directional light is {elevation:.1f} degrees off the plane: the projected shadow "
                f"stretches {1 / max(math.tan(math.radians(elevation)), 1e-9):.0f} sphere radii per radius of "
                f"height (rank 1 at 0 degrees); lift the light or use --shadow-stencil to keep it on the floor")
    if d[1] < 0:
        return "the directional light shines from below the plane: the top of the floor is unlit and has no shadow"
    return None


@detector("shadow-off-floor")
def off_floor(s: Scene) -> str | None:
    """The shadow reaching past the finite floor (hidden on the chapter's black background only)."""
    if not _shadowed(s) or s.shadow_stencil:
        return None
    reach = shadow_reach(s)
    if reach is None or reach <= s.floor_size:
        return None
    return (f"the shadow reaches {reach - s.floor_size:.3g} past the floor's edge ({reach:.3g} against "
            f"{s.floor_size:g}): drawn on nothing; --shadow-stencil keeps it on the floor")


def shadow_reach(s: Scene) -> float | None:
    """The largest |x| or |z| of the sphere's shadow on the plane (in the rotated model frame,
    where the chapter's shadow pass projects), or None when there is none."""
    from shadelab.maths import geometry
    L = np.asarray(s.light_position, float)
    M = geometry.shadow_matrix(s.shadow_plane, L).astype(float)
    t, p = np.meshgrid(np.linspace(0, 2 * np.pi, 48), np.linspace(0, np.pi, 25))
    P = s.sphere_radius * np.stack([np.sin(p) * np.sin(t), np.sin(p) * np.cos(t), np.cos(p), np.ones_like(t)],
                                   -1).reshape(-1, 4)
    P[:, 3] = 1.0
    Q = P @ M.T
    ok = Q[:, 3] > 1e-9                       # GL keeps only w' > 0 (the clipper)
    if not ok.any():
        return None
    Q = Q[ok, :3] / Q[ok, 3:4]
    return float(np.abs(Q[:, [0, 2]]).max())


@detector("shadow-z-fighting")
def z_fighting(s: Scene) -> str | None:
    """The lift of the shadow over the floor below what the depth buffer resolves at its distance."""
    if not _shadowed(s) or s.shadow_stencil or any(s.polygon_offset):
        return None
    far_floor = math.dist(s.eye, (0.0, s.floor_height, 0.0)) + s.floor_size * math.sqrt(2)
    step_eye = depth_step(s, min(far_floor, s.far))
    if abs(s.shadow_lift) < step_eye:
        return (f"the shadow's lift ({s.shadow_lift:g}) is below one {s.depth_bits}-bit depth step at its far side "
                f"({step_eye:.2g} eye units): the floor shows through it; --polygon-offset -1,-1, "
                f"--shadow-stencil, or a nearer far plane")
    return None


# ---------------------------------------------------------------------- depth and tessellation

def depth_step(s: Scene, z: float) -> float:
    """The eye-space depth one step of the depth buffer spans at distance z: window depth
    z_w = f (z - n) / (z (f - n)) has slope f n / ((f - n) z^2)."""
    return (s.far - s.near) * z * z / (s.far * s.near * ((1 << s.depth_bits) - 1))


@detector("depth-precision")
def depth_precision(s: Scene) -> str | None:
    """A near/far ratio the depth buffer cannot resolve across the scene's objects."""
    step_eye = depth_step(s, math.hypot(*s.eye))
    gap = 0.1 * s.sphere_radius
    if step_eye > gap:
        return (f"far/near = {s.far / s.near:.3g}: one {s.depth_bits}-bit depth step is {step_eye:.2g} eye units "
                f"at the scene's distance, more than a tenth of the sphere's radius: surfaces that close swap; "
                f"move the near plane out")
    return None


FLOAT32_EPS = 2.0 ** -23


@detector("near-plane-resolution")
def near_plane_resolution(s: Scene) -> str | None:
    """A surface through the eye with a near plane below float32's resolution of its depths.

    Clipping an edge that runs through the eye at w = near leaves a vertex with w = near beside
    vertices with w ~ the sphere's depth; once near is below float32's step at that depth, the
    rasteriser's 1/w plane cancels to 0 inside the triangle and a perspective-correct varying is
    0/0 (llvmpipe's lp_setup_tri.c plane setup, and real fixed-function GL alike)."""
    if s.mesh_path:
        return None
    d = math.dist(s.eye, (0.0, 0.0, 0.0))          # the sphere's centre, which glRotatef leaves in place
    depth = d + s.sphere_radius
    # a clipped vertex at w = near lands on screen when it is within near tan(fovy / 2) of the view axis
    reach = s.near * (1.0 + math.tan(math.radians(s.fovy) / 2.0) * max(1.0, s.width / s.height))
    if s.near < FLOAT32_EPS * depth and abs(d - s.sphere_radius) <= reach + FLOAT32_EPS * depth:
        return (f"the eye is on the sphere's surface and the near plane ({s.near:g}) is below float32's step at "
                f"its depth ({FLOAT32_EPS * depth:.2g}): the clipped triangles around the eye can interpolate "
                f"0/0 (NaN pixels); move the near plane out to at least {FLOAT32_EPS * depth:.2g} or the eye "
                "off the surface")
    return None


@detector("outline-tessellation")
def outline(s: Scene) -> str | None:
    """An outline coarser than a pixel for the asked size."""
    from shadelab.maths.tessellation import outline_sagitta_px, projected_radius_px
    R = projected_radius_px(s)
    if not math.isfinite(R):
        return None
    sag = outline_sagitta_px(R, s.slices, s.stacks)
    if sag > 1.0:
        return (f"the {s.slices}x{s.stacks} sphere's outline sags up to {sag:.2g} px inside the true one at "
                f"{s.width}x{s.height}: --tessellation auto")
    return None


# ---------------------------------------------------------------------- the lighting model

@detector("gouraud-highlight")
def gouraud_highlight(s: Scene) -> str | None:
    """Gouraud losing (and flickering as the sphere turns) a highlight smaller than the quads, on
    more of the image than --tessellation auto's budget allows."""
    Ks, n = s.effective_specular
    if not s.lighting or s.shading == "phong" or n <= 0 or max(Ks[:3]) <= 0:
        return None
    from shadelab.maths.tessellation import diagonal_angle
    from shadelab.request.tessellation import BUDGET, shading_error_pixels
    if s.mesh_path:
        return None
    alpha = diagonal_angle(s.slices, s.stacks) / 2
    loss = 255.0 * max(Ks[:3]) * (1 - math.cos(alpha) ** n)
    over, _ = shading_error_pixels(s, s.slices, s.stacks)        # the estimate --tessellation auto uses
    share = over / (s.width * s.height)
    if loss > 2.0 and share > BUDGET:
        return (f"with n = {n:g} on {s.slices}x{s.stacks} the highlight can lose up to {loss:.0f}/255 between "
                f"vertices and flicker as the model turns, and {share:.1%} of the image is estimated over "
                f"2/255: --shading phong, or --tessellation auto")
    return None


@detector("shininess-zero")
def shininess_zero(s: Scene) -> str | None:
    """n = 0 with an attenuated positional light: Mesa's (N.L)^(N.L) instead of 1 per vertex."""
    Ks, n = s.effective_specular
    attenuated = s.light_position[3] != 0 and tuple(s.attenuation) != (1.0, 0.0, 0.0)
    if s.lighting and n == 0 and max(Ks[:3]) > 0 and attenuated and s.shading != "phong":
        return ("n = 0 with a distance factor: fixed-function GL (Mesa) gives the highlight (N.L)^(N.L), "
                f"down to {1 - math.exp(-1 / math.e):.0%} less than 1, where the rule says 1; "
                "--shading phong follows the rule, or n > 0")
    return None


@detector("dark-side-highlight")
def dark_side(s: Scene) -> str | None:
    """A light behind the sphere: its highlight cut at the terminator by GL's N.L > 0."""
    Ks, n = s.effective_specular
    if not s.lighting or n <= 0 or max(Ks[:3]) <= 0:
        return None
    from shadelab.maths import glmath
    view = glmath.look_at(s.eye, s.center, s.up).astype(float)
    L = np.asarray(s.light_position[:3], float)
    if s.light_position[3] != 0:
        L = L / s.light_position[3]
    L_eye = view[:3, :3] @ L + (view[:3, 3] if s.light_position[3] != 0 else 0)
    c = view[:3, 3]                                       # the sphere's centre in eye space
    to_light = L_eye - c if s.light_position[3] != 0 else L_eye
    to_eye = -c
    cos_g = float(to_light @ to_eye / (np.linalg.norm(to_light) * np.linalg.norm(to_eye) + 1e-300))
    gamma = math.acos(max(-1.0, min(1.0, cos_g)))
    step = 255.0 * max(Ks[:3]) * math.sin(gamma / 2) ** n
    if gamma > math.pi / 2 and step > 2.0:
        return (f"the light is {math.degrees(gamma):.0f} degrees from the view: GL's N.L > 0 cut leaves a "
                f"{step:.0f}/255 step in the highlight at the terminator (the model's, no shading removes it); "
                f"a larger n hides it")
    return None



# ---------------------------------------------------------------------- flags that change nothing

SPECULAR_FLAGS = {"specular": "--specular", "shininess": "--shininess", "specular_model": "--specular-model",
                  "viewer": "--viewer"}
SHADOW_FLAGS = {"shadow_stencil": "--shadow-stencil", "shadow_blend": "--shadow-blend",
                "polygon_offset": "--polygon-offset", "shadow_clip": "--shadow-clip"}
LIGHTING_FLAGS = {"light_position": "--light", **SPECULAR_FLAGS, "attenuation": "--attenuation",
                  "shading": "--shading", **SHADOW_FLAGS}


def _named(given: set, flags: dict) -> str:
    names = [flag for field_name, flag in flags.items() if field_name in given]
    return " and ".join([", ".join(names[:-1]), names[-1]]) if len(names) > 1 else names[0]


def marker_in_view(s: Scene) -> bool:
    """Whether any of puntos(), the small sphere at the light, can reach the screen."""
    from shadelab.frame import beyond_one_clip_plane, build_frame
    from shadelab.scene import with_overrides

    frame = build_frame(with_overrides(s, marker=True, lighting=True))
    return not all(beyond_one_clip_plane(d) for d in frame.draws if d.name == "marker")


def refused(s: Scene, backend: str | None) -> bool:
    """Whether the backend refuses the request (its render raises one `shadelab: error:` line:
    backends/legacy.py, backends.refuse_fragment_state), so that no warning goes before it."""
    if backend == "legacy":
        return s.shading == "phong" or s.specular_model != "blinn" or s.shadow_clip
    if backend in ("analytic", "pyrender"):
        return s.shadow_stencil or s.shadow_blend or (backend == "pyrender" and s.shadow_clip)
    return False


def flag_findings(s: Scene, given: set, backend: str | None = None) -> list[Finding]:
    """The flags given on the command line (`given`: the Scene fields they set) that cannot change
    this request's picture, each with why: one Finding per reason (none where the backend refuses
    the request: its error says why)."""
    out = []
    if refused(s, backend):
        return out

    def add(mode: str, fields: dict, why: str) -> None:
        hit = set(fields) & given
        if hit:
            out.append(Finding(mode, f"{_named(hit, fields)} {'changes' if len(hit) == 1 else 'change'} nothing "
                                     f"here: {why}"))

    if not s.lighting:
        add("flag-lighting-off", {**LIGHTING_FLAGS, "marker": "--marker" if s.marker else "--no-marker"},
            "GL_LIGHTING is off (--no-lighting): every object keeps its flat colour and the shadow pass and the "
            "marker are not drawn")
        return out
    if s.light_position[3] == 0:
        add("flag-directional-light", {"attenuation": "--attenuation"},
            "the light is directional (--light with w = 0), and GL attenuates only a positional light (OpenGL 2.1, "
            "2.14.1: att = 1 when w = 0): the distance factor is 1")
    ks = tuple(float(x) for x in s.material_specular[:3])
    if not any(ks):
        add("flag-no-specular-material", SPECULAR_FLAGS,
            f"the {s.name} scene has no Especular box: its material's specular colour Ks is {ks} (GL's default; "
            "the demo makes no glMaterial call), so there is no highlight to turn on, sharpen or move; the "
            "specular scene has the box (shadelab render specular)")
    elif not s.specular:
        add("flag-specular-off", {k: v for k, v in SPECULAR_FLAGS.items() if k != "specular"},
            "the Especular box is off (--no-specular): the material is specref2 = (0, 0, 0, 1) with shininess 0, "
            "so there is no highlight")
    shadowed = bool(s.shadow and s.floor)
    if not shadowed:
        add("flag-no-shadow", SHADOW_FLAGS, f"the {s.name} scene draws no floor and no shadow pass (the shadow "
                                            "scene does: shadelab render shadow)")
    else:
        reach = shadow_reach(s)
        if not s.shadow_blend and (reach is None or reach <= s.floor_size):
            add("flag-stencil-unneeded", {"shadow_stencil": "--shadow-stencil"},
                "the shadow lies on the floor and is drawn without blending, so keeping it on the floor and "
                "drawing each pixel once changes no pixel; it matters with --shadow-blend or a shadow past the "
                "floor's edge")
        plane = -s.shadow_plane[3]
        if -s.sphere_radius > plane:
            add("flag-clip-unneeded", {"shadow_clip": "--shadow-clip"},
                f"the sphere lies wholly above the shadow's plane (its lowest point y = {-s.sphere_radius:g}, the "
                f"plane y = {plane:g}): cutting it there removes nothing")
    if "marker" in given and not marker_in_view(s):
        x, y, z = (float(v) for v in s.light_position[:3])
        add("flag-marker-off-screen", {"marker": "--marker" if s.marker else "--no-marker"},
            f"puntos(), the marker at the light ({x:g}, {y:g}, {z:g}), is outside the view; --light moves it")
    if "interpolation" in given and s.interpolation == "scanline" and backend not in (None, "numpy"):
        add("flag-numpy-only", {"interpolation": "--interpolation scanline"},
            f"the chapter's scanline form (5.3) is the numpy backend's; the {backend} backend interpolates as GL "
            "does (--backend numpy)")
    return out
