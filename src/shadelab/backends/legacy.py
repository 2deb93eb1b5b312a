"""The witness: real fixed-function GL running the chapter's own calls, in the chapter's order.

A compatibility-profile context (EGL device platform, surfaceless, or OSMesa) drives
glLightfv, glColorMaterial, gluSphere, glMultMatrixf and friends through PyOpenGL and the
system GLU. It reads the Scene, not the Frame: it is an independent account of what the
chapter's programs draw, and the GLSL path is compared against it pixel by pixel.

One flaw of the witness is GLU's own: for stacks > slices gluSphere takes the bottom apex
normal from sinCache2a[stacks], an entry it never initialised (quad.c), so that one normal is
whatever the stack held. shadelab's geometry uses 0 there; the witness is not deterministic.

PyOpenGL binds one window-system platform per process (PYOPENGL_PLATFORM, read at its first
import): egl unless the first legacy render asks for osmesa.
"""

from __future__ import annotations

import ctypes
import os

import numpy as np

from shadelab.backends import Image
from shadelab.errors import UsageError
from shadelab.frame import Frame
from shadelab.scene import Scene

_platform_bound: str | None = None


def _bind_platform(platform: str) -> None:
    global _platform_bound
    if _platform_bound is None:
        import sys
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
        from shadelab.contexts import CompatEGL, CompatOSMesa
        self.platform = platform
        self.context = CompatEGL() if platform == "egl" else CompatOSMesa()
        self.targets: dict = {}
        self.quadric = None

    def target(self, width, height, float_target):
        from OpenGL import GL
        key = (width, height, float_target)
        if key not in self.targets:
            fbo = GL.glGenFramebuffers(1)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
            color, depth = GL.glGenRenderbuffers(2)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, color)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA32F if float_target else GL.GL_RGBA8,
                                     width, height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, color)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, width, height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, depth)
            if GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER) != GL.GL_FRAMEBUFFER_COMPLETE:
                raise RuntimeError("legacy framebuffer incomplete")
            self.targets[key] = fbo
        return self.targets[key]

    def render(self, frame: Frame, float_target: bool = False) -> Image:
        from OpenGL import GL, GLU
        s = frame.scene
        if s.shading == "phong":
            raise UsageError("the legacy backend has no --shading phong: fixed-function GL lights per vertex")
        if s.specular_model != "blinn":
            raise UsageError("the legacy backend has only --specular-model blinn (fixed-function GL's half vector)")
        self.context.make_current()
        if self.quadric is None:
            self.quadric = GLU.gluNewQuadric()    # GLU_FILL, GLU_SMOOTH, GLU_OUTSIDE, no texture
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.target(s.width, s.height, float_target))
        GL.glDrawBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        reset_state(s)
        display(s, self.quadric)
        GL.glFinish()
        kind = GL.GL_FLOAT if float_target else GL.GL_UNSIGNED_BYTE
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, s.width, s.height, GL.GL_RGBA, kind)
        if float_target:
            rgba = np.frombuffer(data, np.float32).reshape(s.height, s.width, 4)
            return Image(np.ascontiguousarray(rgba[::-1]), 32)
        u8 = np.frombuffer(data, np.uint8).reshape(s.height, s.width, 4)
        return Image(u8=u8[::-1], bits=8)


# ---------------------------------------------------------------------------------------
# The chapter's program, call for call (chapter 5, "Ejemplo Utilizando OpenGL").
# ---------------------------------------------------------------------------------------

def reset_state(s: Scene) -> None:
    """GL keeps state between renders: put back everything a render of s relies on. The listing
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
    GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
    GL.glLineWidth(1.0)
    GL.glProvokingVertex(GL.GL_LAST_VERTEX_CONVENTION)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, GL.GL_FALSE)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SINGLE_COLOR)
    GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, s.model_ambient)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, GL.GL_TRUE if s.viewer == "local" else GL.GL_FALSE)
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_SPECULAR, s.light_specular)
    GL.glLightf(GL.GL_LIGHT0, GL.GL_CONSTANT_ATTENUATION, s.attenuation[0])
    GL.glLightf(GL.GL_LIGHT0, GL.GL_LINEAR_ATTENUATION, s.attenuation[1])
    GL.glLightf(GL.GL_LIGHT0, GL.GL_QUADRATIC_ATTENUATION, s.attenuation[2])
    GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_EMISSION, (0.0, 0.0, 0.0, 1.0))
    GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))
    GL.glMateriali(GL.GL_FRONT_AND_BACK, GL.GL_SHININESS, 0)
    GL.glColor4f(1.0, 1.0, 1.0, 1.0)
    GL.glNormal3f(0.0, 0.0, 1.0)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()


def create(s: Scene) -> None:
    """OglWindowOglCreate (the quadric is made once per context, by the backend)."""
    from OpenGL import GL
    GL.glShadeModel(GL.GL_FLAT if s.shading == "flat" else GL.GL_SMOOTH)   # the book: GL_SMOOTH
    GL.glClearColor(*s.clear_color)
    GL.glClearDepth(1.0)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glDepthFunc(GL.GL_LEQUAL)
    GL.glHint(GL.GL_PERSPECTIVE_CORRECTION_HINT, GL.GL_NICEST)


def resize(s: Scene) -> None:
    """OglWindowOglResize; Camera.OglPerspectiveTransformation() is gluPerspective here."""
    from OpenGL import GL, GLU
    GL.glViewport(0, 0, s.width, s.height)
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    GLU.gluPerspective(s.fovy, s.width / s.height, s.near, s.far)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()


def key_l(s: Scene) -> None:
    """The flag `l`: the listing never shows where GL_LIGHTING is switched; here, before paint."""
    from OpenGL import GL
    if s.lighting:
        GL.glEnable(GL.GL_LIGHTING)
    else:
        GL.glDisable(GL.GL_LIGHTING)


def iluminacion(s: Scene) -> None:
    from OpenGL import GL
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glFrontFace(GL.GL_CCW)
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_AMBIENT, s.light_ambient)     # ambientLight
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_DIFFUSE, s.light_diffuse)     # diffuseLight
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_POSITION, s.light_position)   # lightPos
    GL.glEnable(GL.GL_LIGHT0)
    GL.glEnable(GL.GL_COLOR_MATERIAL)
    GL.glColorMaterial(GL.GL_FRONT, GL.GL_AMBIENT_AND_DIFFUSE)
    GL.glClearColor(*s.clear_color)


def materiales(s: Scene) -> None:
    """The specular demo's glMaterialfv / glMateriali sequence: specref2 and shininess 0, then
    specref1 and the "Brillo" slider when "Especular" is checked. The other two demos make no
    glMaterial call; for them specref1 is (0, 0, 0, 1) and Brillo 0, GL's defaults, so the same
    calls leave their material as it was."""
    from OpenGL import GL
    GL.glMaterialfv(GL.GL_FRONT, GL.GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))   # specref2
    GL.glMateriali(GL.GL_FRONT, GL.GL_SHININESS, 0)
    if s.specular:
        GL.glMaterialfv(GL.GL_FRONT, GL.GL_SPECULAR, s.material_specular)   # specref1
        brillo = s.shininess
        if brillo == int(brillo):
            GL.glMateriali(GL.GL_FRONT, GL.GL_SHININESS, int(brillo))      # the slider's integer
        else:
            GL.glMaterialf(GL.GL_FRONT, GL.GL_SHININESS, brillo)           # beyond the book


def ejes(s: Scene) -> None:
    from OpenGL import GL
    from shadelab.geometry import ARROWHEADS, AXIS_LINES
    GL.glColor3f(*s.axes_color)
    for a, b in zip(AXIS_LINES[0::2], AXIS_LINES[1::2]):
        GL.glBegin(GL.GL_LINES)
        GL.glVertex3f(*a)
        GL.glVertex3f(*b)
        GL.glEnd()
    for k in range(0, 9, 3):
        GL.glBegin(GL.GL_TRIANGLES)
        for v in ARROWHEADS[k:k + 3]:
            GL.glVertex3f(*v)
        GL.glEnd()


def puntos(s: Scene, q) -> None:
    from OpenGL import GL, GLU
    GL.glPushMatrix()
    GL.glColor3f(*s.marker_color)
    GL.glTranslatef(*s.light_position[:3])
    GLU.gluQuadricDrawStyle(q, GLU.GLU_FILL)
    GLU.gluQuadricNormals(q, GLU.GLU_SMOOTH)
    GLU.gluSphere(q, s.marker_radius, s.marker_slices, s.marker_stacks)
    GL.glPopMatrix()


def myShadowMatrix(ground, light) -> None:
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


def suelo(s: Scene) -> None:
    """The shadow demo's floor quad, inside the sphere's glPushMatrix."""
    from OpenGL import GL
    S, H = s.floor_size, s.floor_height            # SIZEFLOOR, HEIGHTFLOOR
    GL.glBegin(GL.GL_QUADS)
    GL.glColor3f(*s.floor_color)
    GL.glNormal3fv((0.0, 1.0, 0.0))                 # floor_normal
    GL.glVertex3f(-S, H, -S)
    GL.glVertex3f(S, H, -S)
    GL.glVertex3f(S, H, S)
    GL.glVertex3f(-S, H, S)
    GL.glEnd()


def display(s: Scene, q) -> None:
    """OglWindowOglPaint. The three demos' bodies are one body with two branches: the shadow
    demo adds the floor and the shadow pass inside the sphere's glPushMatrix; the specular demo
    calls iluminacion() only when l == 1 (with l == 0 lighting is off and it changes no pixel)
    and adds its glMaterial calls."""
    from OpenGL import GL, GLU
    create(s)
    resize(s)
    key_l(s)
    GL.glPushMatrix()
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GLU.gluLookAt(*s.eye, *s.center, *s.up)         # Camera.OglViewTransformation()
    iluminacion(s)
    materiales(s)
    GL.glRotatef(s.angle, 1.0, 1.0, 0.0)
    GL.glPushMatrix()
    GL.glColor3f(*s.sphere_color)
    GLU.gluQuadricDrawStyle(q, GLU.GLU_FILL)
    GLU.gluQuadricNormals(q, GLU.GLU_SMOOTH)
    GLU.gluSphere(q, s.sphere_radius, s.slices, s.stacks)
    if s.floor:
        suelo(s)
        if s.shadow and s.lighting:                  # if (l == 1): the shadow pass
            floor_equation = (0.0, 1.0, 0.0, -(s.floor_height + s.shadow_lift))
            GL.glDisable(GL.GL_LIGHTING)
            GL.glColor4f(*s.shadow_color)
            myShadowMatrix(floor_equation, s.light_position)
            GLU.gluSphere(q, s.sphere_radius, s.slices, s.stacks)
            GL.glEnable(GL.GL_LIGHTING)
    GL.glPopMatrix()
    if s.axes:
        ejes(s)
    if s.lighting and s.marker:                      # if (l == 1) puntos();
        puntos(s, q)
    GL.glPopMatrix()
