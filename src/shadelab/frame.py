"""Scene -> Frame: the ordered list of draws, each carrying all of its state.

The chapter's programs lean on hidden GL state: the light position is multiplied by the
modelview current at glLightfv time; colour material makes every glColor also set the
ambient and diffuse material (even with lighting off); lines and arrowheads have no glNormal
and are lit with the last normal gluSphere emitted; glMaterialfv stays in force for every
later draw. This module replays the chapter's paint body once and writes that state into each
Draw, so that no backend depends on what an earlier draw or render left behind, and no backend
needs the Scene: a Frame says everything a backend reads.

Each Draw also says what it stands for (`shape`: the exact sphere, floor or shadow, for the
ray-cast truth and the peers) and which of the chapter's matrix calls put it where it is
(`calls`, after the camera's view: what the fixed-function witness replays).
"""

from __future__ import annotations

import dataclasses
import weakref
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from shadelab import meshes
from shadelab.errors import UsageError
from shadelab.maths import geometry, glmath
from shadelab.maths.geometry import Mesh
from shadelab.scene import SPECULAR_MODELS, Scene, check_numbers


@dataclass(frozen=True, eq=False)
class Material:
    Ka: np.ndarray  # (4,) ambient, = current colour under colour material
    Kd: np.ndarray  # (4,) diffuse, = current colour under colour material; alpha is the lit alpha
    Ks: np.ndarray  # (4,) specular (glMaterialfv)
    Ke: np.ndarray  # (4,) emission
    n: float        # shininess (glMateriali)


@dataclass(frozen=True, eq=False)
class Light:
    """light0, with the position GL stored in eye space. A directional light's unit L and Blinn's
    H for the infinite viewer are computed once on the CPU as fixed-function GL does (Mesa
    STATE_LIGHT_POSITION_NORMALIZED, STATE_LIGHT_HALF_VECTOR); a draw that GL lights in object
    space carries its own light0 with L and H taken back to its object space."""
    position: np.ndarray     # (4,) eye space, as glLightfv stored it
    Ia: np.ndarray           # (4,) ambient
    Ii: np.ndarray           # (4,) diffuse: the incident intensity Ii of Lambert's law (5.1.1)
    Is: np.ndarray           # (4,) specular
    k: np.ndarray            # (3,) constant, linear, quadratic attenuation
    L: np.ndarray            # (3,) unit direction to a directional light (w = 0)
    H: np.ndarray            # (3,) normalize(L + (0, 0, 1)): Blinn's H for the infinite viewer
    lightPos: np.ndarray     # (4,) the position as the program passed it to glLightfv (world)


@dataclass(frozen=True)
class Camera:
    """gluLookAt(eye, center, up) and gluPerspective(fovy, W/H, near, far): the OglCamera."""
    eye: tuple
    center: tuple
    up: tuple
    fovy: float
    near: float
    far: float


# -- what a draw stands for, exactly (object space of the draw's modelview) ---------------

@dataclass(frozen=True)
class Sphere:
    """gluSphere(radius, slices, stacks) about the origin."""
    radius: float
    slices: int
    stacks: int


@dataclass(frozen=True, eq=False)
class PolygonMesh:
    """A mesh file's polygons (shadelab.meshes) drawn where the sphere was: GL_TRIANGLES, each
    polygon a fan from its first vertex, in file order, with a glNormal at every vertex;
    `mesh` holds the vertices as drawn, `normals` names the rule that made their normals."""
    source: str
    normals: str
    crease: float | None
    mesh: Mesh


@dataclass(frozen=True)
class Floor:
    """The floor quad: the plane y = height, |x|, |z| <= size, lit with `normal`, drawn as
    subdivisions x subdivisions GL_QUADS (the listing's one quad: 1)."""
    height: float
    size: float
    normal: tuple
    subdivisions: int = 1


@dataclass(frozen=True, eq=False)
class Shadow:
    """`caster` flattened by myShadowMatrix(plane, light): the points of the plane a x + b y + c z
    + d = 0 whose segment towards the light meets the caster. The caster and the plane live in
    the object space of `caster_modelview` (the draw's modelview before the shadow matrix)."""
    plane: tuple
    light: tuple
    caster: Sphere | PolygonMesh
    caster_modelview: np.ndarray


# -- per-draw fragment state beyond the chapter's (the shadow fixes; None: GL's default, off) --

@dataclass(frozen=True)
class Stencil:
    """glEnable(GL_STENCIL_TEST); glStencilFunc(func, ref, mask); glStencilOp(sfail, dpfail, dppass).
    The buffer is cleared to 0 and written through glStencilMask(0xff)."""
    func: str       # GL_NEVER, GL_LESS, GL_LEQUAL, GL_GREATER, GL_GEQUAL, GL_EQUAL, GL_NOTEQUAL, GL_ALWAYS
    ref: int
    mask: int
    sfail: str      # GL_KEEP, GL_ZERO, GL_REPLACE, GL_INCR, GL_DECR, GL_INVERT, GL_INCR_WRAP, GL_DECR_WRAP
    dpfail: str
    dppass: str


@dataclass(frozen=True)
class Blend:
    """glEnable(GL_BLEND); glBlendFunc(src, dst), equation GL_FUNC_ADD: C = src_factor Cs + dst_factor Cd."""
    src: str = "GL_SRC_ALPHA"
    dst: str = "GL_ONE_MINUS_SRC_ALPHA"


@dataclass(frozen=True)
class PolygonOffset:
    """glEnable(GL_POLYGON_OFFSET_FILL); glPolygonOffset(factor, units): each triangle's window z
    moves by factor * max(|dz/dx|, |dz/dy|) + units * r, r the depth buffer's smallest step."""
    factor: float
    units: float


@dataclass(frozen=True)
class ClipPlane:
    """glEnable(GL_CLIP_DISTANCE0) with gl_ClipDistance[0] = dot(plane, (P, 1)): the plane (a, b, c, d)
    in the object space of the caster (before the shadow matrix), so that the primitive is clipped
    where a x + b y + c z + d < 0 before it is flattened onto the plane."""
    plane: tuple


# Kilgard's recipe (glut progs/examples/dinoshade.c): the floor writes 3 where it is drawn; the
# shadow draws where 2 < stencil (on the floor) and writes 2 whatever the tests say, so that each
# floor pixel takes the shadow once.
FLOOR_STENCIL = Stencil("GL_ALWAYS", 3, 0xFF, "GL_KEEP", "GL_KEEP", "GL_REPLACE")
SHADOW_STENCIL = Stencil("GL_LESS", 2, 0xFF, "GL_REPLACE", "GL_REPLACE", "GL_REPLACE")


@dataclass(frozen=True, eq=False)
class Draw:
    name: str                   # sphere, floor, shadow, axes, arrowheads, marker: for people
    mesh: Mesh
    shape: Sphere | PolygonMesh | Floor | Shadow | None   # None: no exact form (the axes' lines, the arrowheads)
    calls: tuple                # the matrix calls after the view: ("glRotatef", a, x, y, z), ...
    modelview: np.ndarray       # (4, 4) float32, current at the draw
    mvp: np.ndarray             # (4, 4) float32, projection @ modelview as Mesa multiplies it
    color: np.ndarray           # (4,) the current colour
    lit: bool                   # GL_LIGHTING enabled for this draw
    material: Material          # front material in force (colour material applied)
    current_normal: np.ndarray | None  # object-space normal for meshes without their own
    program: str                # a key of shaders.PROGRAMS: gouraud | phong | flat | unlit | shadow
    # Where fixed-function GL evaluates the lighting for this draw (see lighting_space below) and
    # light0 as the draw's shaders see it there. "eye" for phong shading.
    light_space: str
    light0: Light
    normal_matrix: np.ndarray | None = None   # (3, 3) float32 as Mesa forms it; lit draws only
    stencil: Stencil | None = None              # None: GL_STENCIL_TEST disabled
    blend: Blend | None = None                  # None: GL_BLEND disabled
    polygon_offset: PolygonOffset | None = None  # None: GL_POLYGON_OFFSET_FILL disabled
    clip_plane: ClipPlane | None = None         # None: no user clip plane


@dataclass(frozen=True, eq=False)
class Frame:
    width: int
    height: int
    camera: Camera
    projection: np.ndarray      # (4, 4) float32
    view: np.ndarray            # (4, 4) float32, gluLookAt's matrix
    clear_color: tuple
    light: Light
    Ia_model: np.ndarray        # (4,) light-model ambient
    local_viewer: bool
    specular_model: int         # lighting.BLINN or lighting.PHONG, as glsl/chunks/light0.glsl
    shading: str                # one of scene.SHADINGS
    interpolation: str          # one of scene.INTERPOLATIONS (the numpy backend honours it)
    draws: tuple
    depth_bits: int = 24        # the depth buffer: 16 or 24 bits (unsigned normalised)
    stencil_bits: int = 0       # 8 where a draw uses the stencil (GL_DEPTH24_STENCIL8), else none

    @property
    def depth_format(self) -> str:
        """The render target's depth renderbuffer (Mesa has a stencil with 24-bit depth only)."""
        return "GL_DEPTH24_STENCIL8" if self.stencil_bits else f"GL_DEPTH_COMPONENT{self.depth_bits}"


def lighting_space(s: Scene, modelview: np.ndarray) -> str:
    """Mesa lights in eye space only where it must (main/light.c _mesa_update_tnl_spaces): for a
    positional light, a local viewer, or a modelview that does not preserve lengths. Otherwise
    (a directional light, the infinite viewer, a rotation) it lights in OBJECT space: normals
    as given, the light direction and eye z taken back by the inverse modelview on the CPU.
    Mathematically the same; the rounding differs, which decides N.L > 0 where N.L is ~1e-8.
    Phong's (R.V)^n is not a fixed-function model: the shaders' V = (0, 0, 1) is eye space, so
    that model always lights in eye space."""
    if s.light_position[3] != 0 or s.viewer == "local" or not glmath.is_rotation(modelview) \
            or s.specular_model != "blinn":
        return "eye"
    return "object"


def _light0_for(s: Scene, light: Light, modelview: np.ndarray, program: str) -> tuple[str, Light]:
    if program not in ("gouraud", "flat") or lighting_space(s, modelview) == "eye":
        return "eye", light
    L_raw = glmath.to_object_direction(modelview, light.position[:3])
    eye_z = np.asarray(modelview, np.float32)[2, :3]           # TRANSFORM_NORMAL((0,0,1), MV)
    return "object", dataclasses.replace(light, L=glmath.normalize3(L_raw),
                                         H=glmath.infinite_half_vector(L_raw, eye_z))


@lru_cache(maxsize=32)
def sphere_mesh(radius: float, slices: int, stacks: int) -> Mesh:
    return geometry.glu_sphere(radius, slices, stacks)


@lru_cache(maxsize=8)
def floor_mesh(height: float, size: float, subdivisions: int, splits: tuple) -> Mesh:
    return geometry.floor_grid(height, size, subdivisions, list(splits))


def beyond_one_clip_plane(draw: Draw) -> bool:
    """Whole-draw rejection: the corners of the mesh's bounding box all lie beyond one clip
    plane (by a margin), so every vertex does and no primitive of the draw can reach the screen
    (the marker at the light, off-screen in the sphere scene). The gl and numpy backends skip
    such a draw: the output does not change. A Draw is frozen: the answer is kept with it."""
    beyond = _beyond.get(draw)
    if beyond is None:
        beyond = _beyond[draw] = mesh_beyond_one_clip_plane(draw.mesh, draw.mvp)
    return beyond


def mesh_beyond_one_clip_plane(mesh: Mesh, mvp: np.ndarray) -> bool:
    """Do the corners of the mesh's bounding box, under mvp, all lie beyond one clip plane (by a
    margin)? (--tessellation auto asks it of the marker before its mesh exists.)"""
    clip = bounding_box_corners(mesh) @ np.asarray(mvp, np.float64).T       # (8, 4)
    margin = 1e-4 * (np.abs(clip).max() + 1.0)
    return bool((clip @ PLANES_BY_COLUMN < -margin).all(axis=0).any())


_beyond: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
PLANES_BY_COLUMN = glmath.CLIP_PLANES.T.astype(np.float64)     # (4, 6): clip @ planes, one column each


def bounding_box_corners(mesh: Mesh) -> np.ndarray:
    """(8, 4) float64: the homogeneous corners of the mesh's bounding box, w = 1 (cached in mesh.meta)."""
    c = mesh.meta.get("bbox_corners")
    if c is None:
        P = np.asarray(mesh.positions, np.float64)
        lo, hi = P.min(axis=0), P.max(axis=0)
        c = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        mesh.meta["bbox_corners"] = c
    return c


def outside_view_volume(mvp: np.ndarray, positions: np.ndarray) -> bool:
    """Does any vertex fall outside -w <= x, y, z <= w (llvmpipe's draw module then clips the
    primitive, and takes its pipeline path)?"""
    clip = np.stack([glmath.transform_point(mvp, (*p, 1.0)) for p in positions])
    w = clip[:, 3:4]
    return bool(np.any(np.abs(clip[:, :3]) > w))


def caster(s: Scene) -> tuple[Sphere | PolygonMesh, Mesh]:
    """The object the chapter's scene turns and lights: gluSphere, or the [mesh] in its place."""
    if not s.mesh_path:
        return Sphere(s.sphere_radius, s.slices, s.stacks), sphere_mesh(s.sphere_radius, s.slices, s.stacks)
    loaded = meshes.load(s.mesh_path, s.mesh_normals, s.mesh_crease, s.mesh_scale, s.mesh_translate, s.mesh_fit)
    return PolygonMesh(s.mesh_path, s.mesh_normals, s.mesh_crease, loaded.mesh), loaded.mesh


_AXES = geometry.axes_lines()
_ARROWS = geometry.axes_arrowheads()
FLOOR_NORMAL = (0.0, 1.0, 0.0)    # the listing's floor_normal (its value is the SuperBible's)


def _v4(c) -> np.ndarray:
    c = tuple(c)
    return np.array(c + (1.0,) * (4 - len(c)), np.float32)


# Every number a backend reads stays finite in float32 (shadelab.scene checks each input; these
# bound what they make together): eye-space positions and the light within MAX_EYE, so that a
# distance squared and summed (|VP|^2, normalize) stays finite; clip coordinates within MAX_CLIP,
# so that clipping's differences and interpolations do.
MAX_EYE = 1e18
MAX_CLIP = 1e30


def build_frame(s: Scene) -> Frame:
    """Replay the chapter's paint body for scene s and record every draw with its state; a
    request whose numbers overflow float32 on the way is refused (`check_range`). The Scene is
    checked in float32 again: the atlas, the bench and the sweep make theirs with dataclasses.replace."""
    check_numbers(s)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        try:
            frame = _build_frame(s)
        except np.linalg.LinAlgError:
            raise UsageError("the modelview has no inverse in float32 (the camera's and the model's numbers "
                             "are too far apart in magnitude)") from None
        check_range(frame)
    return frame


def check_range(frame: Frame) -> None:
    """UsageError unless the frame's matrices and light are finite, the light (x, y, z / w) and
    every lit draw within MAX_EYE in eye space, and every draw within MAX_CLIP in clip space.
    The transforms are linear, so the bounding box's corners bound every vertex."""
    light = frame.light
    arrays = [frame.projection, frame.view, light.position, light.L, light.H]
    for draw in frame.draws:
        arrays += [draw.modelview, draw.mvp, draw.light0.position, draw.light0.L, draw.light0.H]
        if draw.normal_matrix is not None:
            arrays.append(draw.normal_matrix)
    if not np.isfinite(np.concatenate([np.ravel(a) for a in arrays])).all():
        raise UsageError("the camera, light and model overflow float32 together (a matrix or the light "
                         "in eye space is not finite)")
    w = float(light.position[3])
    point = float(np.abs(light.position[:3].astype(np.float64) / (w if w != 0 else 1.0)).max())
    if point > MAX_EYE:
        raise UsageError(f"light0 is {point:.3g} away in eye space, beyond {MAX_EYE:g}: its distances "
                         "would overflow float32")
    draws = [draw for draw in frame.draws if len(draw.mesh.positions)]
    if not draws:
        return
    corners = np.stack([bounding_box_corners(draw.mesh) for draw in draws])                    # (D, 8, 4)
    mvps = np.stack([draw.mvp for draw in draws]).astype(np.float64)
    clip = np.abs(corners @ mvps.transpose(0, 2, 1)).max(axis=(1, 2))
    eye = np.abs(corners @ np.stack([draw.modelview for draw in draws]).astype(np.float64).transpose(0, 2, 1))
    eye = eye[..., :3].max(axis=(1, 2))
    for draw, e, c in zip(draws, eye, clip):
        if draw.lit and not e <= MAX_EYE:
            raise UsageError(f"the {draw.name} reaches {e:.3g} in eye space, beyond {MAX_EYE:g}: its "
                             "distances would overflow float32")
        if not c <= MAX_CLIP:
            raise UsageError(f"the {draw.name} reaches {c:.3g} in clip space, beyond {MAX_CLIP:g} "
                             "(float32 clipping would overflow)")


@dataclass(frozen=True, eq=False)
class LitState:
    """What the paint body lights with before its first draw: the camera (gluPerspective,
    gluLookAt), light0 in eye space (glLightfv after gluLookAt), the light model, the specular
    material and its n (glMaterialfv, glMateriali), and the sphere's modelview (glRotatef(angulo,
    1, 1, 0) after gluLookAt), which the floor, the axes and the shadow pass start from."""
    projection: np.ndarray      # (4, 4) float32
    view: np.ndarray            # (4, 4) float32
    light: Light
    Ia_model: np.ndarray        # (4,)
    local_viewer: bool
    specular_model: int         # lighting.BLINN or lighting.PHONG
    Ks: np.ndarray              # (4,)
    n: float
    model: np.ndarray           # (4, 4) float32


def lit_state(s: Scene) -> LitState:
    """The eye-space state of scene s as the paint body sets it (the Frame's and every Draw's,
    and what --tessellation auto estimates with). The user-facing names become the chapter's
    here: the scene's `attenuation` is light0's k = (kc, kl, kq), its `shininess` the n."""
    projection = glmath.perspective(s.fovy, s.width / s.height, s.near, s.far)
    view = glmath.look_at(s.eye, s.center, s.up)                 # Camera.OglViewTransformation()
    position = glmath.transform_point(view, s.light_position)    # iluminacion(): glLightfv
    light = Light(position, _v4(s.light_ambient), _v4(s.light_diffuse), _v4(s.light_specular),
                  np.array(s.attenuation, np.float32),
                  glmath.normalize3(position[:3]), glmath.infinite_half_vector(position[:3]),
                  np.array(s.light_position, np.float32))
    Ks, n = s.effective_specular                                   # glMaterialfv / glMateriali
    model = glmath.rotate(view, s.angle, 1, 1, 0)                  # glRotatef(angulo, 1, 1, 0)
    return LitState(projection, view, light, _v4(s.model_ambient), s.viewer == "local",
                    SPECULAR_MODELS.index(s.specular_model), _v4(Ks), float(n), model)


def material(lit: LitState, color) -> Material:
    """The front material at a draw of colour `color`: glColor* with colour material
    (GL_FRONT, GL_AMBIENT_AND_DIFFUSE) sets Ka and Kd; Ks and n as glMaterialfv left them."""
    color = _v4(color)
    return Material(color, color, lit.Ks, _v4((0, 0, 0)), lit.n)


def _build_frame(s: Scene) -> Frame:
    lit_s = lit_state(s)
    projection, view, light, model = lit_s.projection, lit_s.view, lit_s.light, lit_s.model
    rotate = ("glRotatef", float(s.angle), 1.0, 1.0, 0.0)
    lit_program = s.shading
    draws = []
    state = {"normal": np.array([0, 0, 1], np.float32)}            # GL's initial current normal

    def draw(name, mesh, shape, calls, modelview, color, lit, program=None, **fixes):
        color = _v4(color)                                          # glColor*
        program = program or (lit_program if lit else "unlit")
        space, light0 = _light0_for(s, light, modelview, program)
        draws.append(Draw(name, mesh, shape, calls, modelview, glmath.mul(projection, modelview), color, lit,
                          material(lit_s, color), None if mesh.normals is not None else state["normal"].copy(),
                          program, space, light0, glmath.normal_matrix(modelview) if lit else None, **fixes))
        if mesh.last_normal is not None:
            state["normal"] = mesh.last_normal

    shadow_pass = s.shadow and s.lighting                          # if (l == 1) { ... }
    stencil = s.shadow_stencil and shadow_pass
    sphere, sphere_draw_mesh = caster(s)
    draw("mesh" if s.mesh_path else "sphere", sphere_draw_mesh, sphere, (rotate,), model,
         s.mesh_color if s.mesh_path else s.sphere_color, s.lighting)
    if s.floor:
        # GL_QUADS: the diagonal follows the draw module's path (see geometry.floor_quad); the
        # draw module decides it for the whole glBegin/glEnd batch (tests/test_equivalence.py)
        subdivisions = s.floor_subdivisions
        quad = floor_mesh(s.floor_height, s.floor_size, subdivisions, ("fan",))
        pipeline = s.shading == "flat" or outside_view_volume(glmath.mul(projection, model), quad.positions)
        quad = floor_mesh(s.floor_height, s.floor_size, subdivisions, ("pipeline",)) if pipeline else quad
        draw("floor", quad, Floor(s.floor_height, s.floor_size, FLOOR_NORMAL, subdivisions), (rotate,), model,
             s.floor_color, s.lighting, stencil=FLOOR_STENCIL if stencil else None)
    if shadow_pass:
        # glDisable(GL_LIGHTING); glColor4f(0,0,0,0.9); myShadowMatrix(floor_equation, lightPos); gluSphere
        plane = s.shadow_plane
        M = glmath.mul(model, geometry.shadow_matrix(plane, s.light_position))
        shadow = Shadow(plane, tuple(s.light_position), sphere, model)
        factor, units = (float(v) for v in s.polygon_offset)
        draw("shadow", sphere_draw_mesh, shadow, (rotate, ("myShadowMatrix", plane, tuple(s.light_position))),
             M, s.shadow_color, False, program="shadow",
             stencil=SHADOW_STENCIL if stencil else None, blend=Blend() if s.shadow_blend else None,
             polygon_offset=PolygonOffset(factor, units) if (factor, units) != (0.0, 0.0) else None,
             clip_plane=ClipPlane(plane) if s.shadow_clip else None)
    if s.axes:
        draw("axes", _AXES, None, (rotate,), model, s.axes_color, s.lighting)
        draw("arrowheads", _ARROWS, None, (rotate,), model, s.axes_color, s.lighting)
    if s.marker and s.lighting:
        x, y, z = s.light_position[:3]
        marker = sphere_mesh(s.marker_radius, s.marker_slices, s.marker_stacks)
        draw("marker", marker, Sphere(s.marker_radius, s.marker_slices, s.marker_stacks),
             (rotate, ("glTranslatef", float(x), float(y), float(z))), glmath.translate(model, x, y, z),
             s.marker_color, True)

    camera = Camera(tuple(s.eye), tuple(s.center), tuple(s.up), float(s.fovy), float(s.near), float(s.far))
    return Frame(s.width, s.height, camera, projection, view, tuple(s.clear_color), light, lit_s.Ia_model,
                 lit_s.local_viewer, lit_s.specular_model, s.shading, s.interpolation,
                 tuple(draws), s.depth_bits, 8 if stencil else 0)
