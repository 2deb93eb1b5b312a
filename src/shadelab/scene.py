"""Scenes as data: the chapter's three demos as TOML files, and the user's own.

A flat schema: a few tables of plain values, no scene graph. Every value a scene may set
is listed in SCHEMA with its check; unknown tables or keys are refused. Defaults are the
fixed-function defaults (OpenGL 2.1 section 2.14.1, Mesa main/light.c) and the chapter's choices; the shipped scene
files restate each value the chapter relies on, with its source.
"""

from __future__ import annotations

import math
import os
import stat
import tomllib
import unicodedata
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from shadelab import numbers
from shadelab.errors import UsageError
from shadelab.meshes.reader import MESH_NORMALS, MESH_SUFFIXES, SAMPLE_PREFIX
from shadelab.names import CONTROL, plain_name
from shadelab.numbers import FLOAT32_MAX, FLOAT32_TINY, MAX_COORDINATE

SHADINGS = ("gouraud", "phong", "flat")
SPECULAR_MODELS = ("blinn", "phong")       # in the order of the GLSL uniform specular_model: 0, 1
VIEWERS = ("infinite", "local")
INTERPOLATIONS = ("perspective", "scanline")  # GL smooth; the chapter's 5.3 scanline form (numpy backend)
DEPTH_BITS = (16, 24)    # the depth buffer: GL_DEPTH_COMPONENT16 or 24 (GL_DEPTH24_STENCIL8 with the stencil)
MAX_SCENE_BYTES = 1 << 20  # a scene file is read whole up to 1 MiB (the shipped ones are under 4 KiB)
BUILTIN = ("sphere", "shadow", "specular")


@dataclass(frozen=True)
class Scene:
    name: str
    # output and camera: gluPerspective(fovy, W/H, near, far), gluLookAt(eye, center, up)
    width: int = 512
    height: int = 512
    eye: tuple = (0.0, 0.0, 5.0)
    center: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 1.0, 0.0)
    fovy: float = 45.0
    near: float = 0.1
    far: float = 100.0
    clear_color: tuple = (0.0, 0.0, 0.0, 1.0)
    depth_bits: int = 24
    # light0 (glLightfv) and the light model (glLightModelfv)
    light_position: tuple = (5.0, 5.0, 5.0, 1.0)
    light_ambient: tuple = (0.0, 0.0, 0.0, 1.0)
    light_diffuse: tuple = (1.0, 1.0, 1.0, 1.0)
    light_specular: tuple = (1.0, 1.0, 1.0, 1.0)
    attenuation: tuple = (1.0, 0.0, 0.0)
    model_ambient: tuple = (0.2, 0.2, 0.2, 1.0)
    viewer: str = "infinite"
    # material beside colour material (glMaterialfv GL_SPECULAR, glMateriali GL_SHININESS)
    material_specular: tuple = (0.0, 0.0, 0.0, 1.0)
    shininess: float = 0.0
    # the sphere (gluSphere), the marker puntos(), the axes ejes()
    sphere_radius: float = 1.0
    sphere_color: tuple = (1.0, 0.0, 0.0)
    slices: int = 50
    stacks: int = 50
    # a mesh file drawn where the sphere was ([mesh], shadelab.meshes); "" draws the sphere
    mesh_path: str = ""
    mesh_normals: str = "chapter"
    mesh_crease: float | None = None
    mesh_color: tuple = (1.0, 0.0, 0.0)
    mesh_scale: tuple = (1.0, 1.0, 1.0)
    mesh_translate: tuple = (0.0, 0.0, 0.0)
    mesh_fit: bool = False
    marker_radius: float = 0.1
    marker_color: tuple = (1.0, 1.0, 1.0)
    marker_slices: int = 50
    marker_stacks: int = 50
    axes_color: tuple = (0.4, 0.4, 0.4)
    # the floor and the shadow pass (shadow demo only)
    floor: bool = False
    floor_height: float = -1.5
    floor_size: float = 4.0
    floor_subdivisions: int = 1      # n x n quads (the listing's one quad: 1); --tessellation auto sets it
    floor_color: tuple = (0.0, 0.0, 1.0)
    shadow: bool = False
    shadow_lift: float = 0.01
    shadow_color: tuple = (0.0, 0.0, 0.0, 0.9)
    # the fixes of the planar shadow, all off in the chapter (Kilgard, glut progs/examples/dinoshade.c)
    shadow_stencil: bool = False         # the floor writes the stencil; the shadow draws on it, once per pixel
    shadow_blend: bool = False           # GL_BLEND, GL_SRC_ALPHA / GL_ONE_MINUS_SRC_ALPHA for the shadow pass
    polygon_offset: tuple = (0.0, 0.0)   # glPolygonOffset(factor, units) for the shadow pass; (0, 0) is off
    shadow_clip: bool = False            # clip the caster at the plane before it is projected
    # the chapter's toggles and the renderer's choices
    lighting: bool = True
    specular: bool = True
    axes: bool = True
    marker: bool = True
    angle: float = 0.0
    shading: str = "gouraud"
    specular_model: str = "blinn"
    interpolation: str = "perspective"
    source: str = field(default="", compare=False)

    @property
    def effective_specular(self) -> tuple:
        """The chapter's Especular box: specref1 and the Brillo slider when on, else
        specref2 = (0, 0, 0, 1) and shininess 0."""
        if self.specular:
            return self.material_specular, self.shininess
        return (0.0, 0.0, 0.0, 1.0), 0.0

    @property
    def shadow_plane(self) -> tuple:
        """The listing's floor_equation for myShadowMatrix, (0, 1, 0, -y): the floor's plane
        lifted by shadow_lift, where the shadow is drawn (and, with shadow_clip, the caster cut)."""
        return (0.0, 1.0, 0.0, -(self.floor_height + self.shadow_lift))


# ------------------------------------------------------------------------------- checks

# Each number's description (shadelab.numbers), by Scene field: the TOML reader, validate (the
# flags and every other road, through with_overrides) and the float32 checks read it.
NUMBERS = {
    "width": numbers.SIZE, "height": numbers.SIZE, "eye": numbers.COORDINATE, "center": numbers.COORDINATE,
    "up": numbers.COORDINATE, "fovy": numbers.FOVY, "near": numbers.POSITIVE, "far": numbers.POSITIVE,
    "clear_color": numbers.UNIT, "light_position": numbers.COORDINATE, "light_ambient": numbers.UNIT,
    "light_diffuse": numbers.UNIT, "light_specular": numbers.UNIT, "attenuation": numbers.NON_NEGATIVE,
    "model_ambient": numbers.UNIT, "material_specular": numbers.UNIT, "shininess": numbers.SHININESS,
    "sphere_radius": numbers.LENGTH, "sphere_color": numbers.UNIT, "slices": numbers.SLICES, "stacks": numbers.STACKS,
    "mesh_crease": numbers.CREASE, "mesh_color": numbers.UNIT, "mesh_scale": numbers.SCALE,
    "mesh_translate": numbers.COORDINATE, "marker_radius": numbers.LENGTH, "marker_color": numbers.UNIT,
    "marker_slices": numbers.SLICES, "marker_stacks": numbers.STACKS, "axes_color": numbers.UNIT,
    "floor_height": numbers.COORDINATE, "floor_size": numbers.LENGTH,
    "floor_subdivisions": numbers.FLOOR_SUBDIVISIONS, "floor_color": numbers.UNIT, "shadow_lift": numbers.COORDINATE,
    "shadow_color": numbers.UNIT, "polygon_offset": numbers.POLYGON_OFFSET, "angle": numbers.REAL,
}


def _number(name):
    """A SCHEMA entry (field, check) for a Scene field that holds one number."""
    return name, NUMBERS[name].read


def _vector(name, length):
    """A SCHEMA entry for a Scene field that holds `length` numbers."""
    return name, numbers.Vector(NUMBERS[name], (length,)).read


def _bool(v, what):
    if not isinstance(v, bool):
        raise UsageError(f"{what} must be true or false, got {v!r}")
    return v


def _choice(options):
    def check(v, what):
        if v not in options:
            raise UsageError(f"{what} must be one of {', '.join(options)}, got {v!r}")
        return v
    return check


def _string(v, what):
    if not isinstance(v, str):
        raise UsageError(f"{what} must be a string")
    return v


def _depth_bits(v, what):
    if isinstance(v, bool) or v not in DEPTH_BITS:
        raise UsageError(f"{what} must be 16 or 24, got {v!r}")
    return int(v)


def _size(v, what):
    v = numbers.Vector(numbers.REAL, (2,)).read(v, what)
    for x in v:
        if x != int(x) or not numbers.SIZE.holds(x):
            raise UsageError(f"{what} must be two integers in {numbers.SIZE.range}, got {v!r}")
    return int(v[0]), int(v[1])


def _scale(v, what):
    """One number or three, each > 0."""
    scale = NUMBERS["mesh_scale"]
    return numbers.Vector(scale, (3,)).read(v, what) if isinstance(v, (list, tuple)) else (scale.read(v, what),) * 3


# table -> key -> (Scene field, check)
SCHEMA = {
    "": {"name": ("name", plain_name), "description": (None, _string)},
    "output": {"size": (("width", "height"), _size), "clear_color": _vector("clear_color", 4),
               "depth_bits": ("depth_bits", _depth_bits)},
    "camera": {"eye": _vector("eye", 3), "center": _vector("center", 3), "up": _vector("up", 3),
               "fovy": _number("fovy"), "near": _number("near"), "far": _number("far")},
    "light0": {"position": _vector("light_position", 4), "ambient": _vector("light_ambient", 4),
               "diffuse": _vector("light_diffuse", 4), "specular": _vector("light_specular", 4),
               "attenuation": _vector("attenuation", 3)},
    "light_model": {"ambient": _vector("model_ambient", 4), "viewer": ("viewer", _choice(VIEWERS))},
    "material": {"specular": _vector("material_specular", 4), "shininess": _number("shininess")},
    "sphere": {"radius": _number("sphere_radius"), "color": _vector("sphere_color", 3),
               "slices": _number("slices"), "stacks": _number("stacks")},
    "mesh": {"path": ("mesh_path", _string), "normals": ("mesh_normals", _choice(MESH_NORMALS)),
             "crease": _number("mesh_crease"), "color": _vector("mesh_color", 3),
             "scale": ("mesh_scale", _scale), "translate": _vector("mesh_translate", 3),
             "fit": ("mesh_fit", _bool)},
    "marker": {"radius": _number("marker_radius"), "color": _vector("marker_color", 3),
               "slices": _number("marker_slices"), "stacks": _number("marker_stacks")},
    "axes": {"color": _vector("axes_color", 3)},
    "floor": {"height": _number("floor_height"), "size": _number("floor_size"),
              "subdivisions": _number("floor_subdivisions"), "color": _vector("floor_color", 3)},
    "shadow": {"lift": _number("shadow_lift"), "color": _vector("shadow_color", 4)},
    "toggles": {"lighting": ("lighting", _bool), "specular": ("specular", _bool), "axes": ("axes", _bool),
                "marker": ("marker", _bool), "angle": _number("angle"),
                "shading": ("shading", _choice(SHADINGS)),
                "specular_model": ("specular_model", _choice(SPECULAR_MODELS)),
                "interpolation": ("interpolation", _choice(INTERPOLATIONS)),
                "shadow_stencil": ("shadow_stencil", _bool), "shadow_blend": ("shadow_blend", _bool),
                "polygon_offset": _vector("polygon_offset", 2),
                "shadow_clip": ("shadow_clip", _bool)},
}
# where each field is written in a scene file, for the messages of the roads that do not read one
PATHS = {field: f"{table}.{key}" for table, keys in SCHEMA.items() if table for key, (target, _) in keys.items()
         for field in (target if isinstance(target, tuple) else (target,))}


def scene_from_dict(data: dict, origin: str) -> Scene:
    values: dict = {}
    for key, value in data.items():
        if isinstance(value, dict):
            table = SCHEMA.get(key)
            if table is None or key == "":
                raise UsageError(f"{origin}: unknown table [{key}] (known: {', '.join(k for k in SCHEMA if k)})")
            if key in ("floor", "shadow"):
                values[key] = True
            items = [(f"{key}.{k}", table.get(k), v) for k, v in value.items()]
        else:
            items = [(key, SCHEMA[""].get(key), value)]
        for path, spec, v in items:
            if spec is None:
                raise UsageError(f"{origin}: unknown key {path}")
            target, check = spec
            v = check(v, f"{origin}: {path}")
            if isinstance(target, tuple):
                values.update(zip(target, v))
            elif target is not None:
                values[target] = v
    _mesh_table(data, values, origin)
    if "name" not in values:
        values["name"] = plain_name(Path(origin).stem, f"{origin}: the scene's name, from the file's name,",
                                    "give the scene a name = \"...\" key, or rename the file")
    if values.get("shadow") and not values.get("floor"):
        raise UsageError(f"{origin}: [shadow] needs a [floor] to fall on")
    return validate(Scene(**values, source=origin))


def _mesh_table(data: dict, values: dict, origin: str) -> None:
    """[mesh] replaces [sphere]; its path is relative to the scene file, and stays in its folder."""
    if "mesh" not in data:
        return
    if "sphere" in data:
        raise UsageError(f"{origin}: [mesh] replaces [sphere]: give one of them")
    if "mesh_path" not in values:
        raise UsageError(f"{origin}: [mesh] needs a path")
    values["mesh_path"] = mesh_file(values["mesh_path"], Path(origin).parent, f"{origin}: mesh.path", inside=True)


def mesh_file(path: str, base: Path, what: str, inside: bool = False) -> str:
    """The mesh file's absolute path (`sample:NAME` names a shipped sample), checked to exist.
    `inside` (a path a scene file names): the path, symlinks resolved, must lie in `base` (the
    scene file's folder) or among the shipped samples; one given on the command line is the
    user's own choice and may be anywhere."""
    from shadelab import meshes
    if not path:
        raise UsageError(f"{what} must not be empty")
    if any(unicodedata.category(ch) in CONTROL for ch in path):
        raise UsageError(f"{what} {path!r} holds a control character")
    p = meshes.resolve(path, base)
    if inside:
        real, folder = p.resolve(), Path(base).resolve()
        if not (real.is_relative_to(folder) or real.is_relative_to(meshes.sample_dir().resolve())):
            raise UsageError(f"{what} {path!r} is {real}, outside the scene file's folder {folder}: a scene names "
                             f"only files in its own folder (or below it), or {SAMPLE_PREFIX}NAME")
    meshes.check_path(p)
    return str(p.resolve())


def mesh_scene(path: str) -> Scene:
    """`shadelab render model.obj`: the sphere scene with the mesh in the sphere's place, centred
    and scaled to the unit sphere, named after the file."""
    file = mesh_file(path, Path.cwd(), "mesh")
    name = path[len(SAMPLE_PREFIX):] if path.startswith(SAMPLE_PREFIX) else Path(path).stem
    name = plain_name(name, f"mesh file {path}: the scene's name, from the file's name,", "rename the file")
    return validate(replace(load_scene("sphere"), name=name, mesh_path=file, mesh_fit=True, source=path))


_FIELD_NAMES = tuple(f.name for f in fields(Scene))
POSITIVE = tuple(name for name, n in NUMBERS.items() if n.positive)          # refused when 0 in float32
GEOMETRIC = tuple(name for name, n in NUMBERS.items() if n.coordinate)      # at most MAX_COORDINATE


def check_float32(s: Scene) -> None:
    """Every number of a Scene reaches GL or float32 NumPy as a float32: it must stay finite; a
    value that float32 keeps only as a subnormal is refused (llvmpipe flushes those to 0 in its
    shaders, real fixed-function GL keeps them: the backends would disagree, e.g. shininess
    1e-40 against 0); one that rounds to 0 is the 0 it then is, except where 0 is refused.
    (All at once in NumPy first: this runs on every frame; the loop below names the culprit.)"""
    names, xs = [], []
    for name in _FIELD_NAMES:
        v = getattr(s, name)
        for x in (v if isinstance(v, tuple) else (v,)):
            if not isinstance(x, bool) and isinstance(x, (int, float)):
                names.append(name)
                xs.append(x)
    a = np.abs(np.array(xs, np.float64))
    with np.errstate(over="ignore"):
        a32 = a.astype(np.float32)
    positive = np.array([n in POSITIVE for n in names])
    geometric = np.array([n in GEOMETRIC for n in names])
    if not np.any((a > FLOAT32_MAX) | ~np.isfinite(a32) | ((a32 > 0) & (a32 < FLOAT32_TINY))
                  | (positive & (a32 == 0)) | (geometric & (a32 > MAX_COORDINATE))):
        return
    for name, x in zip(names, xs):
        x32 = abs(numbers.float32(x))
        problem = numbers.float32_problem(x)
        if problem and not math.isfinite(x32):
            raise UsageError(f"{name} = {x:g} {problem}, the number GL takes (at most {FLOAT32_MAX:.3g})")
        if problem:
            raise UsageError(f"{name} = {x:g} {problem} (below {FLOAT32_TINY:.3g}): "
                             "the GPU takes it as 0 and fixed-function GL does not; use 0 or a larger value")
        if name in POSITIVE and x32 == 0:
            raise UsageError(f"{name} = {x:g} is 0 in float32, and it must be greater than 0")
        if name in GEOMETRIC and x32 > MAX_COORDINATE:
            raise UsageError(f"{name} = {x:g} is beyond {MAX_COORDINATE:g} in magnitude: its distances "
                             "would overflow float32")


def check_view_float32(s: Scene) -> None:
    """gluLookAt in float32 as GLU computes it (glmath.look_at): its normalize() leaves a vector
    whose float32 length is 0 as it is, so the view direction and the side vector (view x up)
    must keep a length in float32, or the view matrix is not a rotation."""
    from shadelab.maths import glmath
    view = glmath.look_at(s.eye, s.center, s.up).astype(np.float64)
    if not np.all(np.isfinite(view)):
        raise UsageError("camera.eye, center and up overflow float32 in gluLookAt")
    lengths = np.sqrt((view[:3, :3] ** 2).sum(axis=1))
    if abs(lengths[2] - 1) > 1e-3:
        raise UsageError("camera.eye and camera.center are too close in float32: the view direction has no length")
    if abs(lengths[0] - 1) > 1e-3 or abs(lengths[1] - 1) > 1e-3:
        raise UsageError("camera.up is parallel to the view direction in float32")


def check_numbers(s: Scene) -> None:
    """The float32 checks alone (shadelab.frame.build_frame runs them on every Scene, made by
    validate or by dataclasses.replace): every number, near < far and the view, in float32."""
    check_float32(s)
    if not np.float32(s.near) < np.float32(s.far):
        raise UsageError(f"camera.near ({s.near:g}) must be less than camera.far ({s.far:g}), in float32 too")
    if sum(float(np.float32(k)) for k in s.attenuation) <= 0:
        raise UsageError("light0.attenuation must not be all zero, in float32 too (the distance factor would be "
                         "infinite)")
    check_view_float32(s)


def check_ranges(s: Scene) -> None:
    """Every number in its range (NUMBERS), whichever road made the Scene: a scene file's values
    were checked as they were read, the flags' and other overrides' are here."""
    for name, number in NUMBERS.items():
        v = getattr(s, name)
        for x in (v if isinstance(v, tuple) else () if v is None else (v,)):
            number.refuse(x, PATHS[name])


def validate(s: Scene) -> Scene:
    """Checks that span several values (single values are checked as they are read), and every
    value in float32."""
    plain_name(s.name, f"{s.source}: name" if s.source else "name")   # NAME.png: whichever road named it
    check_float32(s)                       # each number first: the message names it
    check_ranges(s)
    if s.near >= s.far:
        raise UsageError(f"camera.near ({s.near:g}) must be less than camera.far ({s.far:g})")
    forward = [c - e for c, e in zip(s.center, s.eye)]
    if sum(x * x for x in forward) == 0:
        raise UsageError("camera.eye and camera.center must differ")
    cross = (forward[1] * s.up[2] - forward[2] * s.up[1], forward[2] * s.up[0] - forward[0] * s.up[2],
             forward[0] * s.up[1] - forward[1] * s.up[0])
    if sum(x * x for x in cross) == 0:
        raise UsageError("camera.up must not be parallel to the view direction")
    if sum(s.attenuation) <= 0:
        raise UsageError("light0.attenuation must not be all zero (the distance factor would be infinite)")
    check_numbers(s)                       # the same checks in float32, as GL takes the numbers
    if s.mesh_crease is not None and s.mesh_normals in ("face", "file"):
        raise UsageError(f"mesh.crease applies to the averaged normals (chapter, angle, area), "
                         f"not to normals = {s.mesh_normals!r}")
    return validate_shadow_fixes(s)


def validate_shadow_fixes(s: Scene) -> Scene:
    """The shadow fixes act on the shadow pass: a scene without one ([shadow]) refuses them rather
    than ignore them. With the flag l off the pass is not drawn and they change nothing."""
    asked = [name for name, on in (("shadow_stencil", s.shadow_stencil), ("shadow_blend", s.shadow_blend),
                                   ("polygon_offset", tuple(s.polygon_offset) != (0.0, 0.0)),
                                   ("shadow_clip", s.shadow_clip)) if on]
    if asked and not s.shadow:
        flags = ", ".join(f"--{a.replace('_', '-')} (toggles.{a})" for a in asked)
        raise UsageError(f"{flags}: the scene has no shadow pass to change (it needs [floor] and [shadow] tables)")
    if s.shadow_stencil and s.depth_bits == 16:
        raise UsageError("--shadow-stencil needs --depth-bits 24 (output.depth_bits): Mesa has no 16-bit depth "
                         "buffer with a stencil (GL_FRAMEBUFFER_UNSUPPORTED)")
    return s


def read_scene_file(path: str) -> str:
    """The text of a scene file: a regular file (a FIFO, a device or a directory is refused
    before anything is read: opened without blocking, checked by fstat) of at most
    MAX_SCENE_BYTES, in UTF-8."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as e:
        raise UsageError(f"cannot read scene file {path}: {e.strerror or e}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = ("a directory" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
                    else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file")
            raise UsageError(f"cannot read scene file {path}: it is {kind}, not a regular file")
        chunks, size = [], 0
        while size <= MAX_SCENE_BYTES:
            chunk = os.read(fd, MAX_SCENE_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        data = b"".join(chunks)
    except OSError as e:
        raise UsageError(f"cannot read scene file {path}: {e.strerror or e}") from None
    finally:
        os.close(fd)
    if len(data) > MAX_SCENE_BYTES:
        raise UsageError(f"scene file {path} is larger than {MAX_SCENE_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise UsageError(f"cannot read scene file {path}: not UTF-8 text") from None


SCENES_DIR = Path(__file__).parent / "scenes"      # the built-in scene files, beside this module


def load_scene(name_or_path: str) -> Scene:
    """A built-in scene by name (sphere, shadow, specular) or a TOML file by path."""
    if name_or_path.startswith(SAMPLE_PREFIX) or Path(name_or_path).suffix.lower() in MESH_SUFFIXES:
        return mesh_scene(name_or_path)
    if name_or_path in BUILTIN:
        text = (SCENES_DIR / f"{name_or_path}.toml").read_text(encoding="utf-8")
        origin = f"{name_or_path}.toml"
    else:
        path = Path(name_or_path)
        if path.suffix != ".toml":
            raise UsageError(f"unknown scene {name_or_path!r} (built-in: {', '.join(BUILTIN)}; a .toml file; "
                             f"or a mesh file: {', '.join(MESH_SUFFIXES)})")
        text = read_scene_file(name_or_path)
        origin = str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise UsageError(f"{origin}: malformed TOML: {e}") from None
    return scene_from_dict(data, origin)


def with_overrides(scene: Scene, **changes: object) -> Scene:
    """The scene with the CLI's flags applied (None means: keep the scene's value)."""
    known = {f.name for f in fields(Scene)}
    changes = {k: v for k, v in changes.items() if v is not None}
    unknown = set(changes) - known
    if unknown:
        raise TypeError(f"unknown scene fields {sorted(unknown)}")
    return validate(replace(scene, **changes))
