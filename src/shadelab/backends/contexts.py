"""Headless GL contexts on Mesa: EGL (default) and OSMesa, for moderngl; and a
compatibility-profile EGL context for real fixed-function GL through PyOpenGL.

moderngl's glcontext has EGL but no OSMesa backend, yet moderngl.create_context(context=LOADER)
(moderngl/__init__.py create_context) takes any object with load_opengl_function(name),
release(), __enter__ and __exit__; an OSMesa context made current through ctypes, with
OSMesaGetProcAddress as the loader, runs moderngl.
"""

from __future__ import annotations

import ctypes
from typing import TYPE_CHECKING

from shadelab.backends import glprobe, native
from shadelab.errors import UsageError

if TYPE_CHECKING:
    import moderngl

PLATFORMS = ("egl", "osmesa")


class OSMesaLoader:
    """An OSMesa core-profile context, made current on a 1x1 buffer (we draw into FBOs)."""

    def __init__(self, core: bool = True):
        try:
            lib = native.load_osmesa()
        except native.Stop:
            raise glprobe.failure("osmesa") from None
        if core and glprobe.glsl_override_problem():   # OSMesa would crash: glprobe._probe_osmesa
            raise glprobe.failure("osmesa")
        self._lib = lib
        self._ctx = lib.OSMesaCreateContextAttribs(native.osmesa_attributes(core), None)
        if not self._ctx:
            raise glprobe.failure("osmesa")
        self._buf = (ctypes.c_ubyte * 4)()
        self.__enter__()

    def load_opengl_function(self, name: str) -> int:
        return self._lib.OSMesaGetProcAddress(name.encode()) or 0

    def __enter__(self):
        if not self._lib.OSMesaMakeCurrent(self._ctx, self._buf, native.GL_UNSIGNED_BYTE, 1, 1):
            raise UsageError("OSMesaMakeCurrent failed")

    def __exit__(self, *args):
        pass

    def release(self) -> None:
        if self._ctx:
            self._lib.OSMesaDestroyContext(self._ctx)
            self._ctx = None


def create_moderngl_context(platform: str = "egl") -> moderngl.Context:
    """A moderngl context on Mesa, no window. One per process and platform is plenty. The loader
    that made it (glcontext's EGL one or OSMesaLoader) stays in `ctx.extra["loader"]`, for the
    GL entry points moderngl does not wrap (GLCalls)."""
    import moderngl

    if platform == "egl":
        with glprobe.captured_stderr() as said:   # Mesa's loader warnings: folded into the cause
            try:
                import glcontext
                egl = glcontext.get_backend_by_name("egl")
                try:   # the sonames: glcontext's find_library runs ldconfig twice otherwise
                    loader = egl(glversion=330, mode="standalone", libgl="libGL.so.1", libegl="libEGL.so.1")
                except Exception:
                    loader = egl(glversion=330, mode="standalone")
                ctx = moderngl.create_context(context=loader, require=330, standalone=True)
                error = None
            except Exception as e:  # glcontext raises plain Exceptions for missing libs/devices
                error = e
        if error is not None:
            raise glprobe.failure("egl", error) from None
        glprobe.replay(said)
    elif platform == "osmesa":
        loader = OSMesaLoader(core=True)
        try:
            ctx = moderngl.create_context(context=loader, require=330)
        except Exception as e:
            raise glprobe.failure("osmesa", e) from None
    else:
        raise UsageError(f"unknown platform {platform!r} (choose from {', '.join(PLATFORMS)})")
    _require_glsl(loader, platform)
    ctx.extra = {"loader": loader}
    return ctx


def _require_glsl(loader, platform: str) -> None:
    """moderngl's require=330 checks GL_VERSION only; the shaders are #version 330, and
    MESA_GLSL_VERSION_OVERRIDE lowers GL_SHADING_LANGUAGE_VERSION alone."""
    get = ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_uint)(loader.load_opengl_function("glGetString"))
    gl_version, glsl_version = ((get(name) or b"").decode(errors="replace")
                                for name in (native.GL_VERSION, native.GL_SHADING_LANGUAGE_VERSION))
    old = glprobe.too_old(gl_version, glsl_version)
    if old:
        raise glprobe.ContextError(f"cannot use the {'EGL' if platform == 'egl' else 'OSMesa'} context", *old)


class GLCalls:
    """The GL entry points moderngl 5.13 does not wrap, called through the context's own loader
    (load_opengl_function) with ctypes: the stencil state and clear (moderngl has none), and the
    framebuffer objects with a GL_DEPTH_COMPONENT16 or GL_DEPTH24_STENCIL8 renderbuffer
    (moderngl's depth_renderbuffer is GL_DEPTH_COMPONENT24 only)."""

    _u, _i = ctypes.c_uint, ctypes.c_int
    PROTOTYPES = {
        "glStencilFunc": (None, _u, _i, _u), "glStencilOp": (None, _u, _u, _u),
        "glStencilMask": (None, _u), "glClearStencil": (None, _i), "glClear": (None, _u),
        "glGenRenderbuffers": (None, _i, ctypes.POINTER(_u)), "glBindRenderbuffer": (None, _u, _u),
        "glRenderbufferStorage": (None, _u, _u, _i, _i),
        "glGenFramebuffers": (None, _i, ctypes.POINTER(_u)), "glBindFramebuffer": (None, _u, _u),
        "glFramebufferRenderbuffer": (None, _u, _u, _u, _u), "glCheckFramebufferStatus": (_u, _u),
    }

    def __init__(self, loader):
        for name, (restype, *argtypes) in self.PROTOTYPES.items():
            address = loader.load_opengl_function(name)
            if not address:
                raise UsageError(f"the GL context has no {name}")
            setattr(self, name, ctypes.CFUNCTYPE(restype, *argtypes)(address))

    def gen(self, what: str) -> int:
        name = ctypes.c_uint()
        getattr(self, f"glGen{what}s")(1, ctypes.byref(name))
        return name.value


class CompatEGL:
    """A compatibility-profile context for real fixed-function GL through PyOpenGL:
    EGL device platform, eglBindAPI(EGL_OPENGL_API), no attributes, current surfaceless."""

    def __init__(self):
        with glprobe.captured_stderr() as said:    # Mesa's loader warnings: folded into the cause
            try:
                self._create()
                error = None
            except Exception as e:   # PyOpenGL raises EGLError (or fails to load libEGL) on its own
                error = e
        if isinstance(error, UsageError):
            raise error
        if error is not None:
            raise glprobe.failure("egl", error) from None
        glprobe.replay(said)

    def _create(self) -> None:
        from OpenGL import EGL
        from OpenGL.EGL.EXT.device_base import eglQueryDevicesEXT
        from OpenGL.EGL.EXT.platform_base import eglGetPlatformDisplayEXT
        from OpenGL.EGL.EXT.platform_device import EGL_PLATFORM_DEVICE_EXT

        self.EGL = EGL
        count = EGL.EGLint()
        devices = (EGL.EGLDeviceEXT * 8)()
        if not eglQueryDevicesEXT(8, devices, ctypes.pointer(count)) or count.value < 1:
            raise RuntimeError("no EGL device")
        self.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[0], None)
        major, minor = EGL.EGLint(), EGL.EGLint()
        if not EGL.eglInitialize(self.display, ctypes.pointer(major), ctypes.pointer(minor)):
            raise RuntimeError("eglInitialize failed")
        EGL.eglBindAPI(EGL.EGL_OPENGL_API)
        config, n = EGL.EGLConfig(), EGL.EGLint()
        attrs = (EGL.EGLint * 3)(EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT, EGL.EGL_NONE)
        EGL.eglChooseConfig(self.display, attrs, ctypes.pointer(config), 1, ctypes.pointer(n))
        self.context = EGL.eglCreateContext(self.display, config, EGL.EGL_NO_CONTEXT, None)
        if not self.context:
            raise UsageError("eglCreateContext failed for a compatibility-profile context")
        self.make_current()

    def make_current(self) -> None:
        EGL = self.EGL
        if not EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, self.context):
            raise UsageError("eglMakeCurrent (surfaceless) failed")


class CompatOSMesa:
    """OSMesaCreateContextExt-style compatibility context, for PyOpenGL's osmesa platform."""

    def __init__(self):
        self.loader = OSMesaLoader(core=False)

    def make_current(self) -> None:
        self.loader.__enter__()
