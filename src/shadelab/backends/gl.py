"""The GLSL renderer: moderngl on Mesa llvmpipe, EGL or OSMesa, into an offscreen FBO.

Every render sets all the state it depends on (viewport, depth test and function, no
culling, provoking vertex, line width, every uniform of every draw, and per draw its stencil,
blending, polygon offset and clip plane, on or off), so the same Frame gives the same bytes
whatever was rendered before in this context. Work that cannot change the image is not done:
a draw wholly beyond one clip plane (frame.beyond_one_clip_plane: the marker at the
light, off-screen in the chapter's scenes) is not sent, and a uniform is written only when its
value differs from the one this backend last wrote into that program (a program keeps its
uniforms, and only this backend writes them), whatever frame or program ran in between.

moderngl 5.13 wraps blending (blend_func), polygon offset (polygon_offset, which also enables
GL_POLYGON_OFFSET_FILL when non-zero) and glEnable of any enum (enable_direct), but has no
stencil state and no depth-stencil renderbuffer: those are called through the context's own
loader (contexts.GLCalls), and the framebuffer is made with them and handed to moderngl with
detect_framebuffer.
"""

from __future__ import annotations

import weakref

import moderngl
import numpy as np

from shadelab import shaders
from shadelab.backends import Image
from shadelab.backends.contexts import GLCalls, create_moderngl_context
from shadelab.frame import Draw, Frame, beyond_one_clip_plane
from shadelab.maths.geometry import Mesh

# GL enums moderngl does not name (glcorearb.h)
GL = {"GL_NEVER": 0x0200, "GL_LESS": 0x0201, "GL_EQUAL": 0x0202, "GL_LEQUAL": 0x0203, "GL_GREATER": 0x0204,
      "GL_NOTEQUAL": 0x0205, "GL_GEQUAL": 0x0206, "GL_ALWAYS": 0x0207,
      "GL_KEEP": 0x1E00, "GL_ZERO": 0, "GL_REPLACE": 0x1E01, "GL_INCR": 0x1E02, "GL_DECR": 0x1E03,
      "GL_INVERT": 0x150A, "GL_INCR_WRAP": 0x8507, "GL_DECR_WRAP": 0x8508,
      "GL_STENCIL_TEST": 0x0B90, "GL_CLIP_DISTANCE0": 0x3000, "GL_STENCIL_BUFFER_BIT": 0x0400,
      "GL_FRAMEBUFFER": 0x8D40, "GL_RENDERBUFFER": 0x8D41, "GL_COLOR_ATTACHMENT0": 0x8CE0,
      "GL_DEPTH_ATTACHMENT": 0x8D00, "GL_DEPTH_STENCIL_ATTACHMENT": 0x821A, "GL_FRAMEBUFFER_COMPLETE": 0x8CD5,
      "GL_DEPTH_COMPONENT16": 0x81A5, "GL_DEPTH_COMPONENT24": 0x81A6, "GL_DEPTH24_STENCIL8": 0x88F0}


# a draw lit in object space uses its normals as given (Mesa ffvertex_prog.c get_transformed_normal)
OBJECT_SPACE_NORMAL_MATRIX = np.eye(3, dtype=np.float32)
CULL_FROM = 64     # primitives: a smaller draw costs less to send than to test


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
        self.gl = GLCalls(self.ctx.extra["loader"])
        self.programs: dict[str, moderngl.Program] = {}
        self.uniforms: dict[str, tuple[set, dict]] = {}   # program -> (its uniform names, last written)
        self.draw_uniforms = weakref.WeakKeyDictionary()   # Draw -> (its Frame, [(name, key, value)])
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
            self.uniforms[name] = (set(self.programs[name]), {})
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

    def target(self, width: int, height: int, float_target: bool,
               depth: str = "GL_DEPTH_COMPONENT24") -> moderngl.Framebuffer:
        """A framebuffer object: RGBA8 (or RGBA32F) colour and the `depth` renderbuffer."""
        key = (width, height, float_target, depth)
        if key not in self.targets:
            gl = self.gl
            color = self.ctx.renderbuffer((width, height), components=4, dtype="f4" if float_target else "f1")
            zs = gl.gen("Renderbuffer")
            gl.glBindRenderbuffer(GL["GL_RENDERBUFFER"], zs)
            gl.glRenderbufferStorage(GL["GL_RENDERBUFFER"], GL[depth], width, height)
            fbo = gl.gen("Framebuffer")
            gl.glBindFramebuffer(GL["GL_FRAMEBUFFER"], fbo)
            gl.glFramebufferRenderbuffer(GL["GL_FRAMEBUFFER"], GL["GL_COLOR_ATTACHMENT0"], GL["GL_RENDERBUFFER"],
                                         color.glo)
            attachment = "GL_DEPTH_STENCIL_ATTACHMENT" if depth == "GL_DEPTH24_STENCIL8" else "GL_DEPTH_ATTACHMENT"
            gl.glFramebufferRenderbuffer(GL["GL_FRAMEBUFFER"], GL[attachment], GL["GL_RENDERBUFFER"], zs)
            if gl.glCheckFramebufferStatus(GL["GL_FRAMEBUFFER"]) != GL["GL_FRAMEBUFFER_COMPLETE"]:
                raise RuntimeError(f"gl framebuffer with {depth} incomplete")
            self.targets[key] = (self.ctx.detect_framebuffer(fbo), color)   # keep the colour buffer alive
        return self.targets[key][0]

    # -- one frame ----------------------------------------------------------------------
    def render(self, frame: Frame, float_target: bool = False) -> Image:
        ctx = self.ctx
        with ctx:
            fbo = self.target(frame.width, frame.height, float_target, frame.depth_format)
            fbo.use()
            ctx.viewport = (0, 0, frame.width, frame.height)
            ctx.enable_only(moderngl.DEPTH_TEST)      # no blending, no culling
            ctx.depth_func = "<="                     # GL_LEQUAL
            ctx.front_face = "ccw"
            ctx.provoking_vertex = moderngl.LAST_VERTEX_CONVENTION
            ctx.line_width = 1.0
            ctx.wireframe = False
            fbo.clear(*frame.clear_color, depth=1.0)
            if frame.stencil_bits:                    # Kilgard: the stencil cleared to 0
                self.gl.glStencilMask(0xFF)
                self.gl.glClearStencil(0)
                self.gl.glClear(GL["GL_STENCIL_BUFFER_BIT"])
            state = None                              # this render has set no draw's state yet
            for d in frame.draws:
                if len(d.mesh.indices) >= CULL_FROM and beyond_one_clip_plane(d):
                    continue                          # no primitive can reach the screen
                wanted = (d.stencil, d.blend, d.polygon_offset, d.clip_plane)
                if wanted != state:
                    self._fragment_state(d)           # as the previous draw left it otherwise
                    state = wanted
                self._draw(frame, d)
            data = fbo.read(components=4, dtype="f4" if float_target else "f1")
        if float_target:
            rgba = np.frombuffer(data, np.float32).reshape(frame.height, frame.width, 4)
            return Image(np.ascontiguousarray(rgba[::-1]), 32)
        u8 = np.frombuffer(data, np.uint8).reshape(frame.height, frame.width, 4)
        return Image(u8=u8[::-1], bits=8)     # GL's rows run bottom up: a flipped view, no copy

    def _fragment_state(self, d: Draw) -> None:
        """The draw's stencil, blending, polygon offset and clip plane, each set on or off."""
        ctx, gl = self.ctx, self.gl
        if d.stencil is not None:
            st = d.stencil
            ctx.enable_direct(GL["GL_STENCIL_TEST"])
            gl.glStencilFunc(GL[st.func], st.ref, st.mask)
            gl.glStencilOp(GL[st.sfail], GL[st.dpfail], GL[st.dppass])
            gl.glStencilMask(0xFF)
        else:
            ctx.disable_direct(GL["GL_STENCIL_TEST"])
        if d.blend is not None:
            ctx.enable(moderngl.BLEND)
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = getattr(moderngl, d.blend.src[3:]), getattr(moderngl, d.blend.dst[3:])
        else:
            ctx.disable(moderngl.BLEND)
        offset = d.polygon_offset
        ctx.polygon_offset = (offset.factor, offset.units) if offset is not None else (0.0, 0.0)
        if d.clip_plane is not None:
            ctx.enable_direct(GL["GL_CLIP_DISTANCE0"])
        else:
            ctx.disable_direct(GL["GL_CLIP_DISTANCE0"])

    def _draw(self, frame: Frame, d: Draw) -> None:
        prog = self.program(d.program)
        names, written = self.uniforms[d.program]
        cached = self.draw_uniforms.get(d)            # Frame and Draw are frozen: made once per draw
        if cached is None or cached[0]() is not frame:
            items = [(name, uniform_key(value), value)
                     for name, value in uniform_values(frame, d, self.profile).items() if name in names]
            self.draw_uniforms[d] = cached = (weakref.ref(frame), items)
        for name, key, value in cached[1]:
            if written.get(name) != key:              # the program holds it already otherwise
                set_uniform(prog[name], value)
                written[name] = key
        vao = self.vao(d.program, d.mesh)
        mode = moderngl.LINES if d.mesh.primitive == "lines" else moderngl.TRIANGLES
        vao.render(mode)


def uniform_values(frame: Frame, d: Draw, profile: str = "exact") -> dict:
    """Every uniform a draw's program reads, by its GLSL name (a uniform and the field that
    feeds it share a name; light0_L is light0.L). The exact profile adds what glsl/exact/ reads:
    a directional light's CPU-made L and H, Mesa's shininess-0 quirk, and for a draw that GL
    lights in object space the identity as the normal matrix (its light0 is in object space)."""
    values = {"MVP": d.mvp, "color": d.color,
              "clip_plane": d.clip_plane.plane if d.clip_plane is not None else (0.0, 0.0, 0.0, 1.0)}
    if d.lit:
        light, m = d.light0, d.material
        values.update({
            "MV": d.modelview,
            "normal_matrix": d.normal_matrix,
            "use_current_normal": d.current_normal is not None,
            "current_normal": d.current_normal if d.current_normal is not None else (0.0, 0.0, 1.0),
            "light0.position": light.position, "light0.Ia": light.Ia[:3], "light0.Ii": light.Ii[:3],
            "light0.Is": light.Is[:3], "light0.k": light.k,
            "Ia_model": frame.Ia_model[:3], "local_viewer": frame.local_viewer,
            "specular_model": frame.specular_model,
            "Ka": m.Ka, "Kd": m.Kd, "Ks": m.Ks[:3], "Ke": m.Ke[:3], "n": m.n,
        })
        if profile == "exact":
            values.update({
                "light0_L": light.L, "light0_H": light.H,
                # per-vertex programs are the fixed-function equivalent: Mesa's n = 0 quirk too
                "mesa_shininess0_quirk": d.program in ("gouraud", "flat"),
            })
            if d.light_space == "object":
                values["normal_matrix"] = OBJECT_SPACE_NORMAL_MATRIX
    return values


def uniform_key(value) -> tuple:
    """What set_uniform would write, comparable: the kind and the value (arrays as float32 bytes)."""
    if type(value) is np.ndarray and value.dtype == np.float32:
        return (value.shape, value.tobytes())
    if isinstance(value, (bool, np.bool_)):
        return ("bool", bool(value))
    if isinstance(value, (int, float, np.floating)):
        return (type(value).__name__, value)
    a = np.asarray(value, np.float32)
    return (a.shape, a.tobytes())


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
