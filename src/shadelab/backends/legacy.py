"""The witness: real fixed-function GL running the chapter's own calls, in the chapter's order.

A compatibility-profile context (EGL device platform, surfaceless, or OSMesa) drives
glLightfv, glColorMaterial, gluSphere, glMultMatrixf and friends through PyOpenGL and the
system GLU. From the Frame it takes only what the chapter's program takes as input: the
camera, light0 as the program passes it to glLightfv, and for each draw the flag l (lit or
not), its material, its matrix calls (glRotatef, glTranslatef, myShadowMatrix), its colour and
its shape (gluSphere's radius and tessellation, the floor's quad). The matrices, normals, colour material,
current normal and lighting all happen in GL: the GLSL path is compared against them pixel by
pixel, and tests/chapter/chapter.c (the book's listing, in C) checks the draws and their order.

The shadow fixes (--shadow-stencil, --shadow-blend, --polygon-offset, --depth-bits) are Kilgard's
calls (glut progs/examples/dinoshade.c), issued around each draw as that program does. The one it
cannot witness is --shadow-clip: fixed-function clip planes test eye coordinates, which are
taken after the whole modelview (GL 2.1 section 2.12), myShadowMatrix included, and every
projected vertex lies on the plane; a plane tested there is a linear function of the flattened
point, which has lost the side of the plane it came from. Putting the shadow matrix on the
projection stack instead would follow the spec, but Mesa moves clip planes to clip space through
the projection's inverse (main/clip.c _mesa_update_clip_plane), and that projection is singular.

One flaw of the witness is GLU's own: for stacks > slices gluSphere takes the bottom apex
normal from sinCache2a[stacks], an entry it never initialised (quad.c), so that one normal is
whatever the stack held. shadelab's geometry uses 0 there; the witness is not deterministic.

PyOpenGL binds one window-system platform per process (PYOPENGL_PLATFORM, read at its first
import): egl unless the first legacy render asks for osmesa.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING

import numpy as np

from shadelab.backends import Image
from shadelab.errors import UsageError
from shadelab.frame import Draw, Floor, Frame, Material, PolygonMesh, Shadow, Sphere
from shadelab.maths.lighting import BLINN

if TYPE_CHECKING:
    from OpenGL.GLU.quadrics import GLUQuadric

    from shadelab.maths.geometry import Mesh

_platform_bound: str | None = None


def _bind_platform(platform: str) -> None:
    global _platform_bound
    if _platform_bound is None:
        if "OpenGL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") != platform:
            raise UsageError("PyOpenGL is already bound to another platform in this process")
        os.environ["PYOPENGL_PLATFORM"] = platform
        _platform_bound = platform
    elif _platform_bound != platform:
        raise UsageError(f"the legacy backend is bound to {_platform_bound} in this process "
                         f"(PyOpenGL takes one platform per process); run {platform} in a new process")


class LegacyBackend:
    name = "legacy"

    def __init__(self, platform: str = "egl"):
        _bind_platform(platform)
        try:
            from OpenGL import GL, GLU  # noqa: F401
        except ImportError as e:
            raise UsageError(f"the legacy backend needs PyOpenGL and GLU ({e}): pip install PyOpenGL; "
                             "apt-get install libglu1-mesa") from None
        from shadelab.backends.contexts import CompatEGL, CompatOSMesa
        self.platform = platform
        self.context = CompatEGL() if platform == "egl" else CompatOSMesa()
        self.targets: dict = {}
        self.quadric = None

    def target(self, width: int, height: int, float_target: bool, depth: str = "GL_DEPTH_COMPONENT24") -> int:
        from OpenGL import GL
        key = (width, height, float_target, depth)
        if key not in self.targets:
            fbo = GL.glGenFramebuffers(1)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
            color, zs = GL.glGenRenderbuffers(2)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, color)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA32F if float_target else GL.GL_RGBA8,
                                     width, height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, color)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, zs)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, getattr(GL, depth), width, height)
            attachment = GL.GL_DEPTH_STENCIL_ATTACHMENT if depth == "GL_DEPTH24_STENCIL8" else GL.GL_DEPTH_ATTACHMENT
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, zs)
            if GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER) != GL.GL_FRAMEBUFFER_COMPLETE:
                raise RuntimeError("legacy framebuffer incomplete")
            self.targets[key] = fbo
        return self.targets[key]

    def render(self, frame: Frame, float_target: bool = False) -> Image:
        from OpenGL import GL, GLU
        if frame.shading == "phong":
            raise UsageError("the legacy backend has no --shading phong: fixed-function GL lights per vertex")
        if frame.specular_model != BLINN:
            raise UsageError("the legacy backend has only --specular-model blinn (fixed-function GL's half vector)")
        if any(d.clip_plane is not None for d in frame.draws):
            raise UsageError("the legacy backend has no --shadow-clip: a fixed-function clip plane tests eye "
                             "coordinates, after myShadowMatrix has flattened the sphere (use gl or numpy)")
        self.context.make_current()
        if self.quadric is None:
            self.quadric = GLU.gluNewQuadric()    # GLU_FILL, GLU_SMOOTH, GLU_OUTSIDE, no texture
        W, H = frame.width, frame.height
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.target(W, H, float_target, frame.depth_format))
        GL.glDrawBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        reset_state(frame)
        paint(frame, self.quadric)
        GL.glFinish()
        kind = GL.GL_FLOAT if float_target else GL.GL_UNSIGNED_BYTE
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, W, H, GL.GL_RGBA, kind)
        if float_target:
            rgba = np.frombuffer(data, np.float32).reshape(H, W, 4)
            return Image(np.ascontiguousarray(rgba[::-1]), 32)
        u8 = np.frombuffer(data, np.uint8).reshape(H, W, 4)
        return Image(u8=u8[::-1], bits=8)


# ---------------------------------------------------------------------------------------
# The chapter's program, call for call (chapter 5, "Ejemplo Utilizando OpenGL").
# ---------------------------------------------------------------------------------------

def reset_state(f: Frame) -> None:
    """GL keeps state between renders: put back everything a render relies on. The listing
    leaves the light's specular colour, its attenuation and the light model at GL's defaults;
    a user's scene may set them, and they are set here, before the chapter's calls run."""
    from OpenGL import GL
    GL.glDisable(GL.GL_BLEND)
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glDisable(GL.GL_NORMALIZE)
    GL.glDisable(GL.GL_RESCALE_NORMAL)
    GL.glDisable(GL.GL_MULTISAMPLE)
    GL.glDisable(GL.GL_LINE_SMOOTH)
    GL.glDisable(GL.GL_POLYGON_OFFSET_FILL)
    GL.glPolygonOffset(0.0, 0.0)
    GL.glDisable(GL.GL_STENCIL_TEST)
    GL.glStencilFunc(GL.GL_ALWAYS, 0, 0xFF)
    GL.glStencilOp(GL.GL_KEEP, GL.GL_KEEP, GL.GL_KEEP)
    GL.glStencilMask(0xFF)
    GL.glClearStencil(0)
    GL.glBlendFunc(GL.GL_ONE, GL.GL_ZERO)
    GL.glBlendEquation(GL.GL_FUNC_ADD)
    GL.glDisable(GL.GL_CLIP_PLANE0)
    GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
    GL.glLineWidth(1.0)
    GL.glProvokingVertex(GL.GL_LAST_VERTEX_CONVENTION)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, GL.GL_FALSE)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SINGLE_COLOR)
    GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, f.Ia_model)  # @eq 5.1.2 the scene's Ia
    GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, GL.GL_TRUE if f.local_viewer else GL.GL_FALSE)  # @eq 5.2.H V
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_SPECULAR, f.light.Is)  # @eq 5.2.H
    kc, kl, kq = (float(k) for k in f.light.k)
    GL.glLightf(GL.GL_LIGHT0, GL.GL_CONSTANT_ATTENUATION, kc)  # @eq 5.1.3 GL multiplies by 1 / d
    GL.glLightf(GL.GL_LIGHT0, GL.GL_LINEAR_ATTENUATION, kl)  # @eq 5.1.3
    GL.glLightf(GL.GL_LIGHT0, GL.GL_QUADRATIC_ATTENUATION, kq)  # @eq 5.1.3
    GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_EMISSION, (0.0, 0.0, 0.0, 1.0))
    GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))
    GL.glMateriali(GL.GL_FRONT_AND_BACK, GL.GL_SHININESS, 0)
    GL.glColor4f(1.0, 1.0, 1.0, 1.0)
    GL.glNormal3f(0.0, 0.0, 1.0)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()


def create(f: Frame) -> None:
    """OglWindowOglCreate (the quadric is made once per context, by the backend)."""
    from OpenGL import GL
    GL.glShadeModel(GL.GL_FLAT if f.shading == "flat" else GL.GL_SMOOTH)   # @eq 5.3 the book: GL_SMOOTH
    GL.glClearColor(*f.clear_color)
    GL.glClearDepth(1.0)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glDepthFunc(GL.GL_LEQUAL)
    GL.glHint(GL.GL_PERSPECTIVE_CORRECTION_HINT, GL.GL_NICEST)


def resize(f: Frame) -> None:
    """OglWindowOglResize; Camera.OglPerspectiveTransformation() is gluPerspective here."""
    from OpenGL import GL, GLU
    GL.glViewport(0, 0, f.width, f.height)
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    c = f.camera
    GLU.gluPerspective(c.fovy, f.width / f.height, c.near, c.far)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()


def key_l(d: Draw) -> None:
    """The flag `l`: the listing never shows where GL_LIGHTING is switched; here, before each
    draw, as the draw has it (the shadow pass switches it off and on again itself)."""
    from OpenGL import GL
    if d.lit:
        GL.glEnable(GL.GL_LIGHTING)  # @eq 5.2.H the whole model, per vertex
    else:
        GL.glDisable(GL.GL_LIGHTING)


def iluminacion(f: Frame) -> None:
    from OpenGL import GL
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glFrontFace(GL.GL_CCW)
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_AMBIENT, f.light.Ia)           # @eq 5.1.2 ambientLight
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_DIFFUSE, f.light.Ii)           # @eq 5.1.1 diffuseLight: Ii
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_POSITION, f.light.lightPos)    # lightPos
    GL.glEnable(GL.GL_LIGHT0)
    GL.glEnable(GL.GL_COLOR_MATERIAL)
    GL.glColorMaterial(GL.GL_FRONT, GL.GL_AMBIENT_AND_DIFFUSE)  # @eq 5.1.1 5.1.2 Kd = Ka = glColor
    GL.glClearColor(*f.clear_color)


def materiales(m: Material) -> None:
    """The specular demo's glMaterialfv / glMateriali sequence: specref2 and n = 0, then specref1
    and the "Brillo" slider's n when "Especular" is checked; here before each draw, with the
    draw's material (colour material sets its Ka and Kd from glColor). The other two demos make
    no glMaterial call; for them the material in force is (0, 0, 0, 1) and 0, GL's defaults, so
    the same calls leave their material as it was."""
    from OpenGL import GL
    GL.glMaterialfv(GL.GL_FRONT, GL.GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))   # specref2
    GL.glMateriali(GL.GL_FRONT, GL.GL_SHININESS, 0)
    if np.any(m.Ks[:3] != 0) or m.n != 0:                                 # if (Especular->Checked)
        GL.glMaterialfv(GL.GL_FRONT, GL.GL_SPECULAR, m.Ks)                # @eq 5.2.H specref1: Ks
        if m.n == int(m.n):
            GL.glMateriali(GL.GL_FRONT, GL.GL_SHININESS, int(m.n))        # @eq 5.2.H the slider's n
        else:
            GL.glMaterialf(GL.GL_FRONT, GL.GL_SHININESS, m.n)             # beyond the book


def matrix_calls(d: Draw) -> None:
    """The draw's matrix calls after the view: glRotatef(angulo, 1, 1, 0), puntos()'s
    glTranslatef(lightPos), the shadow pass's myShadowMatrix(floor_equation, lightPos)."""
    from OpenGL import GL
    for name, *args in d.calls:
        if name == "myShadowMatrix":
            myShadowMatrix(*args)
        else:
            getattr(GL, name)(*args)


def ejes(d: Draw) -> None:
    """One half of ejes(): its three GL_LINES (each +5 to -5) or its three arrowheads, each in a
    glBegin of its own, with glColor3f(0.4, 0.4, 0.4) and no glNormal."""
    from OpenGL import GL
    GL.glColor3f(*d.color[:3])
    mode, n = (GL.GL_LINES, 2) if d.mesh.primitive == "lines" else (GL.GL_TRIANGLES, 3)
    for k in range(0, len(d.mesh.positions), n):
        GL.glBegin(mode)
        for v in d.mesh.positions[k:k + n]:
            GL.glVertex3f(*v)
        GL.glEnd()


def esfera(d: Draw, q: GLUQuadric) -> None:
    """glColor3f; gluQuadricDrawStyle(GLU_FILL); gluQuadricNormals(GLU_SMOOTH); gluSphere: the
    chapter's sphere, and puntos()'s marker at the light."""
    from OpenGL import GL, GLU
    GL.glColor3f(*d.color[:3])
    GLU.gluQuadricDrawStyle(q, GLU.GLU_FILL)
    GLU.gluQuadricNormals(q, GLU.GLU_SMOOTH)  # @eq 5.3 a unit normal at each vertex, N_v
    GLU.gluSphere(q, d.shape.radius, d.shape.slices, d.shape.stacks)


def myShadowMatrix(ground: tuple | np.ndarray, light: tuple | np.ndarray) -> None:
    """Kilgard's shadowMatrix as the listing prints it: GLfloat shadowMat[4][4], glMultMatrixf."""
    from OpenGL import GL
    g = np.asarray(ground, np.float32)
    lp = np.asarray(light, np.float32)
    dot = np.float32(g[0] * lp[0] + g[1] * lp[1] + g[2] * lp[2] + g[3] * lp[3])
    shadowMat = np.zeros((4, 4), np.float32)   # shadowMat[column][row]
    for col in range(4):
        for row in range(4):
            shadowMat[col][row] = (dot if row == col else np.float32(0)) - lp[row] * g[col]
    GL.glMultMatrixf(shadowMat)


def sombra(d: Draw, q: GLUQuadric) -> None:
    """The shadow pass: glDisable(GL_LIGHTING); glColor4f(0, 0, 0, 0.9); (myShadowMatrix, in the
    draw's calls); gluSphere; glEnable(GL_LIGHTING)."""
    from OpenGL import GL, GLU
    GL.glDisable(GL.GL_LIGHTING)
    GL.glColor4f(*d.color)
    caster = d.shape.caster
    if isinstance(caster, PolygonMesh):
        polygons(caster.mesh)
    else:
        GLU.gluSphere(q, caster.radius, caster.slices, caster.stacks)
    GL.glEnable(GL.GL_LIGHTING)


def malla(d: Draw) -> None:
    """A mesh file in the sphere's place: glColor3f, then its polygons."""
    from OpenGL import GL
    GL.glColor3f(*d.color[:3])
    polygons(d.shape.mesh)


def polygons(mesh: Mesh) -> None:
    """The mesh's triangles (each polygon a fan from its first vertex, in file order) from vertex
    and normal arrays: glDrawElements(GL_TRIANGLES), the same primitives glBegin(GL_TRIANGLES)
    with a glNormal3fv before each glVertex3fv would make. GL leaves the current normal
    indeterminate after an array draw (OpenGL 2.1, section 2.8); immediate mode would have left
    the last vertex's, and the axes drawn next are lit with it, so it is set to that."""
    from OpenGL import GL
    P = np.ascontiguousarray(mesh.positions, np.float32)
    N = np.ascontiguousarray(mesh.normals, np.float32)
    indices = np.ascontiguousarray(mesh.indices, np.uint32)
    GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
    GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
    GL.glVertexPointer(3, GL.GL_FLOAT, 0, P)
    GL.glNormalPointer(GL.GL_FLOAT, 0, N)
    GL.glDrawElements(GL.GL_TRIANGLES, indices.size, GL.GL_UNSIGNED_INT, indices)
    GL.glDisableClientState(GL.GL_NORMAL_ARRAY)
    GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
    GL.glNormal3fv(N[indices[-1, -1]])


def suelo(d: Draw) -> None:
    """The shadow demo's floor quad, inside the sphere's glPushMatrix; subdivided (beyond the
    book, for --tessellation auto) it is subdivisions x subdivisions quads in the same glBegin, row by row."""
    from OpenGL import GL
    S, H, subdivisions = d.shape.size, d.shape.height, d.shape.subdivisions   # SIZEFLOOR, HEIGHTFLOOR
    GL.glBegin(GL.GL_QUADS)
    GL.glColor3f(*d.color[:3])
    GL.glNormal3fv(d.shape.normal)                  # floor_normal
    if subdivisions == 1:
        GL.glVertex3f(-S, H, -S)
        GL.glVertex3f(S, H, -S)
        GL.glVertex3f(S, H, S)
        GL.glVertex3f(-S, H, S)
    else:
        e = np.linspace(-S, S, subdivisions + 1).astype(np.float32)
        e[0], e[-1] = np.float32(-S), np.float32(S)
        for j in range(subdivisions):
            for i in range(subdivisions):
                GL.glVertex3f(e[i], H, e[j])
                GL.glVertex3f(e[i + 1], H, e[j])
                GL.glVertex3f(e[i + 1], H, e[j + 1])
                GL.glVertex3f(e[i], H, e[j + 1])
    GL.glEnd()


def fixes_on(d: Draw) -> None:
    """Kilgard's state around one draw (dinoshade.c): the floor with glStencilFunc(GL_ALWAYS, 3,
    0xff), glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE); the shadow with glStencilFunc(GL_LESS, 2,
    0xff), glStencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE), GL_BLEND and GL_POLYGON_OFFSET_FILL."""
    from OpenGL import GL
    if d.stencil is not None:
        st = d.stencil
        GL.glEnable(GL.GL_STENCIL_TEST)
        GL.glStencilFunc(getattr(GL, st.func), st.ref, st.mask)
        GL.glStencilOp(getattr(GL, st.sfail), getattr(GL, st.dpfail), getattr(GL, st.dppass))
    if d.blend is not None:
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(getattr(GL, d.blend.src), getattr(GL, d.blend.dst))
    if d.polygon_offset is not None:
        GL.glEnable(GL.GL_POLYGON_OFFSET_FILL)
        GL.glPolygonOffset(d.polygon_offset.factor, d.polygon_offset.units)


def fixes_off(d: Draw) -> None:
    """Undo fixes_on after the draw, as dinoshade.c does."""
    from OpenGL import GL
    if d.polygon_offset is not None:
        GL.glDisable(GL.GL_POLYGON_OFFSET_FILL)
    if d.blend is not None:
        GL.glDisable(GL.GL_BLEND)
    if d.stencil is not None:
        GL.glDisable(GL.GL_STENCIL_TEST)


def paint(f: Frame, q: GLUQuadric) -> None:
    """OglWindowOglPaint: the view, iluminacion(), then each draw under its own matrix calls,
    with its own lighting switch and material. The listing nests them as glPushMatrix (sphere,
    floor, shadow pass) glPopMatrix; ejes(); puntos(): each draw here restores the matrix it
    found, which is the same. The specular demo calls iluminacion() only when l == 1; with
    l == 0 lighting is off and it changes no pixel."""
    from OpenGL import GL, GLU
    create(f)
    resize(f)
    GL.glPushMatrix()
    stencil = GL.GL_STENCIL_BUFFER_BIT if f.stencil_bits else 0   # Kilgard clears it to 0 too
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT | stencil)
    c = f.camera
    GLU.gluLookAt(*c.eye, *c.center, *c.up)         # Camera.OglViewTransformation()
    iluminacion(f)
    for d in f.draws:
        GL.glPushMatrix()
        key_l(d)
        materiales(d.material)
        matrix_calls(d)
        fixes_on(d)
        if isinstance(d.shape, Shadow):
            sombra(d, q)
        elif isinstance(d.shape, Sphere):
            esfera(d, q)
        elif isinstance(d.shape, PolygonMesh):
            malla(d)
        elif isinstance(d.shape, Floor):
            suelo(d)
        else:
            ejes(d)
        fixes_off(d)
        GL.glPopMatrix()
    GL.glPopMatrix()
