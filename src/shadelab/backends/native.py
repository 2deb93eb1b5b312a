"""Mesa's libraries through ctypes, each call's failure in its own words: dlopen() with
dlerror's message, libEGL's entry points and enums (EGL 1.5 egl.h, eglext.h) with the queries
shadelab makes of it, and libOSMesa by its sonames with the attributes of its contexts
(GL/osmesa.h). shadelab.backends.glprobe builds its probes on these, shadelab.backends.contexts
its OSMesa context.
"""

from __future__ import annotations

import ctypes
from ctypes.util import find_library

# EGL 1.5 (egl.h) and the extensions' enums (eglext.h)
EGL_ERRORS = {0x3000: "EGL_SUCCESS", 0x3001: "EGL_NOT_INITIALIZED", 0x3002: "EGL_BAD_ACCESS",
              0x3003: "EGL_BAD_ALLOC", 0x3004: "EGL_BAD_ATTRIBUTE", 0x3005: "EGL_BAD_CONFIG",
              0x3006: "EGL_BAD_CONTEXT", 0x3007: "EGL_BAD_CURRENT_SURFACE", 0x3008: "EGL_BAD_DISPLAY",
              0x3009: "EGL_BAD_MATCH", 0x300A: "EGL_BAD_NATIVE_PIXMAP", 0x300B: "EGL_BAD_NATIVE_WINDOW",
              0x300C: "EGL_BAD_PARAMETER", 0x300D: "EGL_BAD_SURFACE", 0x300E: "EGL_CONTEXT_LOST"}
EGL_EXTENSIONS, EGL_NONE, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT = 0x3055, 0x3038, 0x3033, 0x0001
EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_OPENGL_API = 0x3040, 0x0008, 0x30A2
EGL_CONTEXT_MAJOR_VERSION, EGL_CONTEXT_MINOR_VERSION = 0x3098, 0x30FB
EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT = 0x30FD, 0x0001
EGL_PLATFORM_DEVICE_EXT, EGL_PLATFORM_SURFACELESS_MESA = 0x313F, 0x31DD
GL_RENDERER, GL_VERSION, GL_SHADING_LANGUAGE_VERSION = 0x1F01, 0x1F02, 0x8B8C

# the client extensions that name an EGL platform (EGL_EXT_platform_base), and what each needs
PLATFORM_EXTENSIONS = {
    "device": (("EGL_EXT_platform_device",), "none (headless; shadelab's default, through glcontext)"),
    "surfaceless": (("EGL_MESA_platform_surfaceless",), "none (headless)"),
    "gbm": (("EGL_KHR_platform_gbm", "EGL_MESA_platform_gbm"), "a DRM render node, /dev/dri/renderD*"),
    "x11": (("EGL_KHR_platform_x11", "EGL_EXT_platform_x11"), "an X server ($DISPLAY)"),
    "xcb": (("EGL_EXT_platform_xcb",), "an X server ($DISPLAY)"),
    "wayland": (("EGL_KHR_platform_wayland", "EGL_EXT_platform_wayland"), "a Wayland compositor"),
}
HEADLESS = ("device", "surfaceless")

# OSMesa's attribute names and values (GL/osmesa.h)
OSMESA_FORMAT, OSMESA_DEPTH_BITS, OSMESA_STENCIL_BITS = 0x22, 0x30, 0x31
OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_COMPAT_PROFILE = 0x33, 0x34, 0x35
OSMESA_CONTEXT_MAJOR_VERSION, OSMESA_CONTEXT_MINOR_VERSION = 0x36, 0x37
OSMESA_RGBA, GL_UNSIGNED_BYTE = 0x1908, 0x1401


class Stop(Exception):
    """A native call that failed: `step` (the stage it stopped at) and `detail` (the call and
    what it returned)."""

    def __init__(self, step: str, detail: str):
        super().__init__(step, detail)
        self.step, self.detail = step, detail


def one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


def load_library(soname: str) -> ctypes.CDLL:
    """dlopen(soname), or Stop("load", dlerror's words)."""
    try:
        return ctypes.CDLL(soname)
    except OSError as e:
        raise Stop("load", f"{soname}: {one_line(e)}") from None


def string(getter, name: int) -> str:
    """A C string query (glGetString, eglQueryString) as text, "" for NULL."""
    value = getter(name)
    return value.decode(errors="replace") if value else ""


# ------------------------------------------------------------------ EGL

class EGL:
    """libEGL through ctypes: the core entry points, and the extensions' through eglGetProcAddress."""

    def __init__(self):
        self.gl = load_library("libGL.so.1")     # glcontext loads it too, for the GL entry points
        lib = self.lib = load_library("libEGL.so.1")
        vp, i, u = ctypes.c_void_p, ctypes.c_int, ctypes.c_uint
        for name, restype, argtypes in (
                ("eglGetError", i, []), ("eglQueryString", ctypes.c_char_p, [vp, i]),
                ("eglInitialize", u, [vp, ctypes.POINTER(i), ctypes.POINTER(i)]),
                ("eglChooseConfig", u, [vp, ctypes.POINTER(i), ctypes.POINTER(vp), i, ctypes.POINTER(i)]),
                ("eglBindAPI", u, [u]), ("eglCreateContext", vp, [vp, vp, vp, ctypes.POINTER(i)]),
                ("eglMakeCurrent", u, [vp, vp, vp, vp]), ("eglDestroyContext", u, [vp, vp]),
                ("eglGetProcAddress", vp, [ctypes.c_char_p])):
            f = getattr(lib, name)
            f.restype, f.argtypes = restype, argtypes
        self.glGetString = self.proc("glGetString", ctypes.c_char_p, u)

    def proc(self, name: str, restype, *argtypes):
        address = self.lib.eglGetProcAddress(name.encode())
        return ctypes.CFUNCTYPE(restype, *argtypes)(address) if address else None

    def error(self) -> str:
        code = self.lib.eglGetError()
        return f"{EGL_ERRORS.get(code, 'EGL error')} (0x{code:04X})"

    def extensions(self) -> list[str]:
        """The client extensions: eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS)."""
        return string(lambda n: self.lib.eglQueryString(None, n), EGL_EXTENSIONS).split()

    def query_devices(self) -> list:
        """eglQueryDevicesEXT's devices (at most 16); Stop("devices") when the call fails."""
        query = self.proc("eglQueryDevicesEXT", ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                          ctypes.POINTER(ctypes.c_int))
        found, devs = ctypes.c_int(), (ctypes.c_void_p * 16)()
        if not query or not query(16, devs, ctypes.byref(found)):
            raise Stop("devices", f"eglQueryDevicesEXT failed: {self.error()}")
        return [devs[k] for k in range(found.value)]


def client_extensions() -> list[str]:
    """EGL's client extensions; [] without libEGL."""
    try:
        return EGL().extensions()
    except Stop:
        return []


def platforms(extensions: list[str]) -> dict[str, str]:
    """The EGL platforms this libEGL offers -> what each needs."""
    return {name: needs for name, (exts, needs) in PLATFORM_EXTENSIONS.items() if set(exts) & set(extensions)}


def devices() -> list[str]:
    """Each EGL device's extensions (EGL_MESA_device_software: llvmpipe; EGL_EXT_device_drm: a GPU)."""
    try:
        egl = EGL()
        found = egl.query_devices()
    except Stop:
        return []
    describe = egl.proc("eglQueryDeviceStringEXT", ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)
    if not describe:
        return []
    return [string(lambda n, d=device: describe(d, n), EGL_EXTENSIONS) for device in found]


def platform_display(egl: EGL, platform: str):
    """eglGetPlatformDisplayEXT for a headless `platform`: surfaceless, or the device platform's
    device 0 (glcontext's device_index); Stop at the step that fails."""
    get_display = egl.proc("eglGetPlatformDisplayEXT", ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                           ctypes.POINTER(ctypes.c_int))
    if not get_display:
        raise Stop("client", "eglGetPlatformDisplayEXT is missing: no EGL vendor library answered")
    needed = PLATFORM_EXTENSIONS[platform][0]
    if not set(egl.extensions()) & set(needed):
        raise Stop("client", f"libEGL offers no {' or '.join(needed)}")
    if platform == "surfaceless":
        return get_display(EGL_PLATFORM_SURFACELESS_MESA, None, None)
    found = egl.query_devices()
    if not found:
        raise Stop("devices", "eglQueryDevicesEXT found no EGL device")
    return get_display(EGL_PLATFORM_DEVICE_EXT, found[0], None)


# ------------------------------------------------------------------ OSMesa

def load_osmesa() -> ctypes.CDLL:
    """libOSMesa by its sonames (Mesa 22 ships .so.8), else ldconfig's name, with the
    prototypes of the calls shadelab makes; Stop("load") with the first dlerror when none loads."""
    first = None
    for name in ("libOSMesa.so.8", "libOSMesa.so.6", None):
        if name is None:
            name = find_library("OSMesa")     # runs ldconfig: only after the sonames failed
            if not name:
                break
        try:
            lib = load_library(name)
        except Stop as e:
            first = first or e
            continue
        lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
        lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_int,
                                          ctypes.c_int]
        lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        return lib
    raise first


def osmesa_attributes(core: bool = True) -> ctypes.Array:
    """OSMesaCreateContextAttribs' list: RGBA, depth 24, stencil 8, and OpenGL 3.3 core or the
    compatibility profile."""
    attrs = [OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8]
    if core:
        attrs += [OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                  OSMESA_CONTEXT_MINOR_VERSION, 3, 0]
    else:
        attrs += [OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0]
    return (ctypes.c_int * len(attrs))(*attrs)
