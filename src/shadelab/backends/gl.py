"""The GLSL renderer: moderngl on Mesa llvmpipe, EGL or OSMesa, into an offscreen FBO.

Every render sets all the state it depends on (viewport, depth test and function, no
blending, no culling, provoking vertex, line width, every uniform of every draw), so the
same Frame gives the same bytes whatever was rendered before in this context.
"""

from __future__ import annotations

import weakref

import moderngl
import numpy as np

from shadelab import shaders
from shadelab.backends import Image
from shadelab.contexts import create_moderngl_context
from shadelab.frame import Draw, Frame
from shadelab.geometry import Mesh
from shadelab.scene import SPECULAR_MODELS


class GLBackend:
    """profile: "exact" (default; glsl/exact/ over the chunks: equals real fixed-function GL) or
    "plain" (the chapter's equations as a student reads them); overrides: {glsl path: (label,
    text)}, a student's chunk spliced in (shadelab exercise check)."""
    name = "gl"

    def __init__(self, platform: str = "egl", profile: str = "exact", overrides: dict | None = None):
        self.platform = platform
        self.profile = profile
        self.overrides = overrides
        self.ctx = create_moderngl_context(platform)
        self.programs: dict[str, moderngl.Program] = {}
        self.buffers = weakref.WeakKeyDictionary()   # Mesh -> (vbo_P, vbo_N | None, ibo)
        self.targets: dict = {}

    # -- resources, created once and reused ------------------------------------------
    def program(self, name: str) -> moderngl.Program:
        if name not in self.programs:
            vert, frag = shaders.program_shaders(name, "330", self.profile, self.overrides)
            try:
                self.programs[name] = self.ctx.program(vertex_shader=vert.text, fragment_shader=frag.text)
            except moderngl.Error as e:   # the log names chunk files and their lines
                log = shaders.map_program_log(str(e), vert, frag)
                lines = [x.strip() for x in log.splitlines() if x.strip() and not set(x.strip()) <= {"="}]
                lines = [x for x in lines if x not in ("GLSL Compiler failed", "GLSL Linker failed",
                                                         "vertex_shader", "fragment_shader")]
                raise shaders.ShaderError(f"the {name} program does not build: " + "; ".join(lines)) from None
        return self.programs[name]

    def vao(self, program_name: str, mesh: Mesh) -> moderngl.VertexArray:
        """The mesh's buffers and one vertex array per program, kept as long as the mesh lives."""
        entry = self.buffers.get(mesh)
        if entry is None:
            ctx = self.ctx
            vbo_n = None if mesh.normals is None else ctx.buffer(np.ascontiguousarray(mesh.normals, "f4"))
            entry = self.buffers[mesh] = {
                "P": ctx.buffer(np.ascontiguousarray(mesh.positions, "f4")), "N": vbo_n,
                "indices": ctx.buffer(np.ascontiguousarray(mesh.indices, "u4")), "vaos": {}}
        if program_name not in entry["vaos"]:
            prog = self.program(program_name)
            content = [(entry["P"], "3f", "in_P")]
            if entry["N"] is not None and "in_N" in prog:
                content.append((entry["N"], "3f", "in_N"))
            entry["vaos"][program_name] = self.ctx.vertex_array(
                prog, content, index_buffer=entry["indices"], index_element_size=4)
        return entry["vaos"][program_name]

    def target(self, width: int, height: int, float_target: bool) -> moderngl.Framebuffer:
        key = (width, height, float_target)
        if key not in self.targets:
            color = self.ctx.renderbuffer((width, height), components=4, dtype="f4" if float_target else "f1")
            depth = self.ctx.depth_renderbuffer((width, height))   # GL_DEPTH_COMPONENT24
            self.targets[key] = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        return self.targets[key]

    # -- one frame ----------------------------------------------------------------------
    def render(self, frame: Frame, float_target: bool = False) -> Image:
        ctx = self.ctx
        with ctx:
            fbo = self.target(frame.width, frame.height, float_target)
            fbo.use()
            ctx.viewport = (0, 0, frame.width, frame.height)
            ctx.enable_only(moderngl.DEPTH_TEST)      # no blending, no culling
            ctx.depth_func = "<="                     # GL_LEQUAL
            ctx.front_face = "ccw"
            ctx.provoking_vertex = moderngl.LAST_VERTEX_CONVENTION
            ctx.line_width = 1.0
            ctx.wireframe = False
            fbo.clear(*frame.clear_color, depth=1.0)
            for d in frame.draws:
                self._draw(frame, d)
            data = fbo.read(components=4, dtype="f4" if float_target else "f1")
        if float_target:
            rgba = np.frombuffer(data, np.float32).reshape(frame.height, frame.width, 4)
            return Image(np.ascontiguousarray(rgba[::-1]), 32)
        u8 = np.frombuffer(data, np.uint8).reshape(frame.height, frame.width, 4)
        return Image(u8=u8[::-1], bits=8)     # GL's rows run bottom up: a flipped view, no copy

    def _draw(self, frame: Frame, d: Draw) -> None:
        prog = self.program(d.program)
        for name, value in uniform_values(frame, d, self.profile).items():
            if name in prog:
                set_uniform(prog[name], value)
        vao = self.vao(d.program, d.mesh)
        mode = moderngl.LINES if d.mesh.primitive == "lines" else moderngl.TRIANGLES
        vao.render(mode)


def uniform_values(frame: Frame, d: Draw, profile: str = "exact") -> dict:
    """Every uniform a draw's program reads, by its GLSL name (a uniform and the field that
    feeds it share a name). The exact profile adds what glsl/exact/ reads: a directional
    light's CPU-made L and H, object-space lighting and Mesa's shininess-0 quirk."""
    values = {"MVP": d.mvp, "color": d.color}
    if d.lit:
        light, m = d.light0, d.material
        values.update({
            "MV": d.modelview,
            "normal_matrix": d.normal_matrix,
            "use_current_normal": d.current_normal is not None,
            "current_normal": d.current_normal if d.current_normal is not None else (0.0, 0.0, 1.0),
            "light0.position": light.position, "light0.Ia": light.Ia[:3], "light0.Id": light.Id[:3],
            "light0.Is": light.Is[:3], "light0.k": light.k,
            "Ia_model": frame.Ia_model[:3], "local_viewer": frame.local_viewer,
            "specular_model": SPECULAR_MODELS.index(frame.specular_model),
            "Ka": m.Ka, "Kd": m.Kd, "Ks": m.Ks[:3], "Ke": m.Ke[:3], "n": m.n,
        })
        if profile == "exact":
            values.update({
                "light0.L": light.L, "light0.H": light.H,
                "object_space": d.light_space == "object",
                # per-vertex programs are the fixed-function equivalent: Mesa's n = 0 quirk too
                "mesa_shininess0_quirk": d.program in ("gouraud", "flat"),
            })
    return values


def set_uniform(u, value) -> None:
    if isinstance(value, (bool, np.bool_)):
        u.value = bool(value)
    elif isinstance(value, (int, float, np.floating)):
        u.value = value
    else:
        a = np.asarray(value, np.float32)
        if a.ndim == 2:               # GLSL matrices are column-major
            a = a.T
        u.write(np.ascontiguousarray(a).tobytes())
