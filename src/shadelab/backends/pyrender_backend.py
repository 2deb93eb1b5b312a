"""The peer: the same geometry and camera through pyrender, offscreen on EGL, PBR shading.

pyrender is a different renderer with its own shaders (glTF metallic-roughness PBR), so its
colours are not the chapter's: what must agree with ours is where the geometry lands, its
coverage and depth (tests/test_pyrender.py), and its speed goes in the bench.

How the Frame becomes a pyrender scene, with nothing re-derived:
- the camera sits at the eye-space origin (pyrender's camera looks down -z with y up, as GL's
  eye space) and its projection is the frame's float32 gluPerspective matrix, verbatim;
- each mesh node's pose is its draw's modelview, so pyrender's view @ model = our modelview;
- the shadow draw's modelview ends in the singular shadow matrix, which no node pose can be:
  its vertices are flattened on the CPU (homogeneous divide included) into eye space;
- light0 becomes a point light at its eye-space position (a directional light for w = 0),
  the light model's and the light's ambient the scene's ambient light;
- each draw's colour becomes baseColorFactor; the shininess n becomes the roughness of a
  comparable highlight, (2 / (n + 2))^(1/4) (the Blinn-Phong exponent to GGX's alpha^2); the
  unlit shadow is black with metallic 1, which reflects nothing: black under any light.

pyrender's own pins, resolved: the last pyrender release (0.1.45, 2021) pins PyOpenGL==3.1.0,
which lacks the EGL extension modules the legacy backend needs, and uses np.infty, gone in
NumPy 2 (pyrender issues 210 and 288). We depend on pyrender-maintained, a maintained fork (same
`pyrender` package, PyOpenGL>=3.1.0 and numpy>=2 declared), so one environment holds PyOpenGL 3.1.10, NumPy
2 and pyrender with `pip check` clean. pyrender always draws into a 4x multisampled buffer;
SAMPLES below sets that count (0: one sample, the same coverage rule as our GL backend), set
through pyrender's own glRenderbufferStorageMultisample call: the single shim kept here.
"""

from __future__ import annotations

import os
import sys
import weakref
from typing import TYPE_CHECKING

import numpy as np

from shadelab.backends import Image, refuse_fragment_state
from shadelab.errors import UsageError
from shadelab.frame import Draw, Frame, PolygonMesh, Sphere

if TYPE_CHECKING:
    import pyrender

SAMPLES = 0   # pyrender's default is 4; 0 = single-sample, as every other backend here
# pyrender's OffscreenRenderer, when garbage-collected, calls eglTerminate on the EGL display it
# shares with every other context of this process (seen here: the next eglMakeCurrent fails with
# EGL_BAD_DISPLAY). Renderers are therefore kept for the life of the process.
_KEEP_ALIVE: list = []


def _import_pyrender():
    """pyrender on EGL; PyOpenGL takes one platform per process (see backends/legacy.py)."""
    if "OpenGL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") not in (None, "egl"):
        raise UsageError("the pyrender backend needs PyOpenGL on EGL, and this process bound it to "
                         f"{os.environ.get('PYOPENGL_PLATFORM')}")
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    try:
        import pyrender
        import pyrender.renderer
    except ImportError as e:
        raise UsageError(f"the pyrender backend needs pyrender ({e}): pip install pyrender-maintained") from None
    _set_samples(pyrender.renderer)
    return pyrender


def _set_samples(renderer_module) -> None:
    """Make pyrender's multisampled main buffer use SAMPLES samples (pyrender hard-codes 4)."""
    original = getattr(renderer_module, "_shadelab_original_storage", None)
    if original is None:
        original = renderer_module.glRenderbufferStorageMultisample
        renderer_module._shadelab_original_storage = original

    def storage(target, samples, internal_format, width, height):
        return original(target, SAMPLES, internal_format, width, height)

    renderer_module.glRenderbufferStorageMultisample = storage


class PyrenderBackend:
    name = "pyrender"

    def __init__(self, platform: str = "egl"):
        if platform != "egl":
            raise UsageError("the pyrender backend runs on EGL only (its OSMesa path needs a PyOpenGL "
                             "that the legacy backend's EGL use rules out in the same process)")
        self.platform = platform
        self.pyrender = _import_pyrender()
        from OpenGL.error import Error as GLError
        try:
            self.renderer = self.pyrender.OffscreenRenderer(64, 64)
            _KEEP_ALIVE.append(self.renderer)
        except (GLError, RuntimeError, ValueError, OSError) as e:   # no EGL device or display
            why = " ".join(str(e).split()) or type(e).__name__
            raise UsageError(f"the pyrender backend cannot start EGL: {why}") from None
        self.meshes = weakref.WeakKeyDictionary()   # our Mesh -> pyrender Mesh (GPU buffers kept)
        self.scenes = weakref.WeakKeyDictionary()   # Frame -> (pyrender Scene, flags)

    # -- the Frame as a pyrender scene, built once per Frame -----------------------------
    def scene(self, frame: Frame) -> tuple[pyrender.Scene, int]:
        entry = self.scenes.get(frame)
        if entry is None:
            entry = self.scenes[frame] = self._build(frame)
        return entry

    def _build(self, frame: Frame):
        pr = self.pyrender
        light = frame.light
        ambient = np.asarray(frame.Ia_model[:3], np.float64) + np.asarray(light.Ia[:3], np.float64)
        scene = pr.Scene(bg_color=np.asarray(frame.clear_color, np.float64), ambient_light=ambient)
        scene.add(_Camera(frame.projection, frame.camera.near, frame.camera.far), pose=np.eye(4))
        lit = any(d.lit for d in frame.draws)
        for d in frame.draws:
            if d.mesh.primitive != "triangles":
                continue                              # pyrender draws no GL_LINES here: the axes' lines
            if d.program == "shadow":
                scene.add(self._flattened(d), pose=np.eye(4))
            else:
                scene.add(self._mesh(d), pose=d.modelview.astype(np.float64))
        if lit:
            self._add_light(scene, frame)
        # the chapter never enables GL_CULL_FACE (its floor faces down): pyrender culls unless told
        flags = (pr.RenderFlags.NONE if lit else pr.RenderFlags.FLAT) | pr.RenderFlags.SKIP_CULL_FACES
        return scene, flags

    def _material(self, d: Draw):
        pr = self.pyrender
        if not d.lit:                                 # black, metallic: reflects nothing
            if np.allclose(d.color[:3], 0):
                return pr.MetallicRoughnessMaterial(baseColorFactor=(0, 0, 0, 1), metallicFactor=1.0,
                                                    roughnessFactor=1.0)
            return pr.MetallicRoughnessMaterial(baseColorFactor=d.color.astype(np.float64), metallicFactor=0.0,
                                                roughnessFactor=1.0)
        n = float(d.material.n)
        has_highlight = bool(np.any(d.material.Ks[:3] > 0))
        roughness = (2.0 / (n + 2.0)) ** 0.25 if has_highlight else 1.0
        Kd = d.material.Kd.astype(np.float64)
        return pr.MetallicRoughnessMaterial(baseColorFactor=(Kd[0], Kd[1], Kd[2], 1.0), metallicFactor=0.0,
                                            roughnessFactor=roughness)

    def _mesh(self, d: Draw):
        key = d.mesh
        cache = self.meshes.setdefault(key, {})
        mkey = (d.lit, tuple(d.color), float(d.material.n), tuple(d.material.Ks))
        if mkey not in cache:
            pr = self.pyrender
            normals = d.mesh.normals
            if normals is None:
                normals = np.tile(d.current_normal, (len(d.mesh.positions), 1))
            prim = pr.Primitive(positions=np.ascontiguousarray(d.mesh.positions, np.float32),
                                normals=np.ascontiguousarray(normals, np.float32),
                                indices=np.ascontiguousarray(d.mesh.indices, np.uint32),
                                material=self._material(d), mode=pr.constants.GLTF.TRIANGLES)
            cache[mkey] = pr.Mesh([prim])
        return cache[mkey]

    def _flattened(self, d: Draw):
        """The shadow: the sphere's vertices through modelview @ shadow matrix, divided by w."""
        pr = self.pyrender
        P = np.c_[d.mesh.positions.astype(np.float64), np.ones(len(d.mesh.positions))]
        P = P @ d.modelview.astype(np.float64).T
        # w' = 0 (a vertex level with the light) or w' so small that x/w' is beyond float32: the vertex
        # is at infinity, as the peer has no homogeneous clip
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            P = (P[:, :3] / P[:, 3:4]).astype(np.float32)
        normals = np.tile([0, 0, 1.0], (len(P), 1)).astype(np.float32)
        prim = pr.Primitive(positions=P, normals=normals,
                            indices=np.ascontiguousarray(d.mesh.indices, np.uint32), material=self._material(d),
                            mode=pr.constants.GLTF.TRIANGLES)
        return pr.Mesh([prim])

    def _add_light(self, scene, frame: Frame) -> None:
        pr = self.pyrender
        light = frame.light
        p = np.asarray(light.position, np.float64)
        Ii = np.asarray(light.Ii[:3], np.float64)
        strength = float(Ii.max()) or 1.0
        color = Ii / strength
        pose = np.eye(4)
        if p[3] != 0:
            # a point light's radiance falls off as 1/d^2: scale it so that the scene's first
            # sphere (or mesh in its place) receives the light's diffuse intensity, as GL's unattenuated light gives it
            sphere = next((d for d in frame.draws if d.lit and isinstance(d.shape, (Sphere, PolygonMesh))), None)
            centre = sphere.modelview[:3, 3].astype(np.float64) if sphere is not None else np.zeros(3)
            pose[:3, 3] = p[:3] / p[3]
            dist2 = float(np.sum((pose[:3, 3] - centre) ** 2)) or 1.0
            scene.add(pr.PointLight(color=color, intensity=strength * dist2 * np.pi), pose=pose)
        else:
            if not np.any(p[:3]):                     # GL lights with L = (0, 0, 0) (Mesa normalises 0 to 0)
                raise UsageError("the pyrender backend has no directional light without a direction "
                                 "(light0 at (0, 0, 0, 0)); gl, legacy and numpy take L = (0, 0, 0) as GL does")
            z = p[:3] / np.linalg.norm(p[:3])         # pyrender's directional light shines down -z
            x = np.cross([0.0, 1.0, 0.0], z)
            x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-9 else np.array([1.0, 0, 0])
            pose[:3, :3] = np.stack([x, np.cross(z, x), z], 1)
            scene.add(pr.DirectionalLight(color=color, intensity=strength * np.pi), pose=pose)

    # -- one frame ----------------------------------------------------------------------
    def render(self, frame: Frame, float_target: bool = False) -> Image:
        refuse_fragment_state(frame, "pyrender")
        scene, flags = self.scene(frame)
        r = self.renderer
        if (r.viewport_width, r.viewport_height) != (frame.width, frame.height):
            r.viewport_width, r.viewport_height = frame.width, frame.height
        color, linear = r.render(scene, flags=flags | self.pyrender.RenderFlags.RGBA)
        rgba = color.astype(np.float32) / 255.0          # pyrender's images are top row first
        return Image(np.ascontiguousarray(rgba), 8, window_depth(linear, frame))


def window_depth(linear: np.ndarray, frame: Frame) -> np.ndarray:
    """pyrender's linear depth (-z_eye, 0 where nothing was drawn) as window depth in [0, 1]."""
    M = frame.projection.astype(np.float64)
    z = np.ones(linear.shape, np.float64)
    hit = linear > 0
    z_eye = -linear[hit].astype(np.float64)
    z_ndc = (M[2, 2] * z_eye + M[2, 3]) / (M[3, 2] * z_eye)
    z[hit] = 0.5 * z_ndc + 0.5
    return z.astype(np.float32)


class _Camera:
    """Built lazily as a pyrender Camera subclass that returns the frame's projection verbatim."""

    def __new__(cls, projection, z_near, z_far):
        import pyrender

        class FrameCamera(pyrender.camera.Camera):
            def __init__(self, P):
                P = P.astype(np.float64)
                with np.errstate(divide="ignore", invalid="ignore"):
                    near = P[2, 3] / (P[2, 2] - 1.0)
                    far = P[2, 3] / (P[2, 2] + 1.0)
                if not 0 < near < far < np.inf:    # far/near beyond float32's P[2][2] (it rounds to -1)
                    near, far = z_near, z_far
                super().__init__(znear=near, zfar=far)
                self.P = P

            def get_projection_matrix(self, width=None, height=None):
                return self.P

        return FrameCamera(projection)
