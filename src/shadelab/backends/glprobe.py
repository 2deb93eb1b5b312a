"""Each way to a headless GL context on Mesa, tried step by step with ctypes, and when one fails,
its real cause: the library dlopen() refused and dlerror()'s words, the EGL error code by name,
a driver path that does not exist, the GL and GLSL versions of the context Mesa does give.

    probe_egl("device") / probe_egl("surfaceless") / probe_osmesa() -> Probe
    failure("egl" | "osmesa") -> ContextError   (what contexts.py raises when a context fails)

glcontext (moderngl's EGL loader) takes the EGL device platform, device 0, and asks for a 3.3
core context (glcontext/egl.cpp meth_create_context); probe_egl("device") takes the same steps,
so its cause is the cause of that failure. Mesa prints what its loader could not open on stderr
(src/egl/main/egllog.c _eglLog); those lines are captured (captured_stderr) and kept as the
probe's log, so that a failure prints one line rather than Mesa's four and ours.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import sys
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

from shadelab.errors import UsageError

GLSL_NEEDED = (3, 30)        # the shaders are #version 330 core (glsl/)
GL_NEEDED = (3, 3)
PACKAGES_FILE = Path(__file__).resolve().parent.parent / "debian-packages.txt"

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

# the environment variables that change which driver Mesa and glvnd load, or what it offers
ENVIRONMENT = ("LIBGL_DRIVERS_PATH", "LIBGL_DRIVERS_DIR", "MESA_LOADER_DRIVER_OVERRIDE", "GALLIUM_DRIVER",
               "LIBGL_ALWAYS_SOFTWARE", "MESA_GL_VERSION_OVERRIDE", "MESA_GLSL_VERSION_OVERRIDE",
               "__EGL_VENDOR_LIBRARY_FILENAMES", "__EGL_VENDOR_LIBRARY_DIRS", "EGL_PLATFORM", "LD_LIBRARY_PATH",
               "LD_PRELOAD", "LP_NUM_THREADS", "LP_NATIVE_VECTOR_WIDTH")


class ContextError(UsageError):
    """A GL context that would not start: `cause` (what failed, found), `fix` (what to do)."""

    def __init__(self, what: str, cause: str, fix: str):
        super().__init__(f"{what}: {cause}" + (f"; {fix}" if fix else ""))
        self.what, self.cause, self.fix = what, cause, fix


@dataclass
class Probe:
    """One way to a context, tried: `ok`, and the facts of the context it gave, or at which step
    it stopped (`step`, `detail`: the call and what it returned) and the cause found for that."""
    name: str
    ok: bool = False
    renderer: str = ""
    gl_version: str = ""
    glsl_version: str = ""
    mesa_version: str = ""
    threads: int | None = None          # llvmpipe rasterizer threads this context started
    step: str = ""
    detail: str = ""
    cause: str = ""
    fix: str = ""
    log: list = field(default_factory=list)    # what Mesa printed on stderr meanwhile

    def as_dict(self) -> dict:
        return asdict(self)


class Stop(Exception):
    def __init__(self, step: str, detail: str):
        super().__init__(step, detail)
        self.step, self.detail = step, detail


# ------------------------------------------------------------------ what Mesa prints

@contextlib.contextmanager
def captured_stderr():
    """File descriptor 2 into a temporary file for the block (Mesa writes with fprintf(stderr));
    yields a list that holds the lines once the block ends."""
    lines: list[str] = []
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()               # what Python wrote before stays outside
    try:
        saved = os.dup(2)
    except OSError:                      # no stderr at all: nothing to capture
        yield lines
        return
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines.extend(x.strip() for x in tmp.read().decode(errors="replace").splitlines() if x.strip())


def replay(lines: list[str]) -> None:
    """Mesa's lines back on stderr (a context that started: whatever it said stays visible)."""
    if lines:
        os.write(2, ("\n".join(lines) + "\n").encode())


# ------------------------------------------------------------------ libraries and packages

def packages() -> list[tuple[str, str, str]]:
    """(package, the file of it shadelab loads or '-', what for), from debian-packages.txt."""
    rows = []
    for line in PACKAGES_FILE.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, provides, what = (line.split(None, 2) + ["", ""])[:3]
            rows.append((name, provides, what))
    return rows


def package_of(filename: str) -> str | None:
    return next((p for p, f, _ in packages() if f == filename), None)


def load_library(soname: str) -> ctypes.CDLL:
    """dlopen(soname), or Stop("load", dlerror's words)."""
    try:
        return ctypes.CDLL(soname)
    except OSError as e:
        raise Stop("load", f"{soname}: {one_line(e)}") from None


def explain_load(detail: str) -> tuple[str, str]:
    soname, _, error = detail.partition(": ")
    package = package_of(soname)
    if "cannot open shared object file" in error:
        return (f"{soname} is not installed (dlopen: {error})",
                f"sudo apt-get install {package}" if package else f"install the library {soname}")
    # found, yet not loadable: name where dlopen found it (dlerror starts with the path)
    where = error.split(":", 1)[0]
    cause = f"{soname} cannot be loaded (dlopen: {error})"
    for var in ("LD_LIBRARY_PATH", "LD_PRELOAD"):
        value = os.environ.get(var, "")
        if value and any(where.startswith(d.rstrip("/") + "/") or where == d for d in re.split("[: ]", value) if d):
            return cause, f"{where} comes from {var}={value}: remove it from {var}"
    return cause, f"reinstall it: sudo apt-get install --reinstall {package}" if package else "reinstall it"


def loaded_path(fragment: str) -> str | None:
    """The path of a library this process has mapped whose name contains `fragment`."""
    try:
        for line in Path("/proc/self/maps").read_text().splitlines():
            path = line.split(None, 5)[-1] if line.count(" ") >= 5 else ""
            if fragment in os.path.basename(path):
                return path
    except OSError:
        pass
    return None


def default_driver_dir() -> str | None:
    """Mesa's own dri directory: beside the libEGL_mesa it loaded, in dri/ (Debian's layout,
    /usr/lib/<multiarch>/dri; Mesa's DEFAULT_DRIVER_DIR, meson option dri-drivers-path)."""
    lib = loaded_path("libEGL_mesa.so") or loaded_path("libOSMesa.so") or loaded_path("libGLX_mesa.so")
    return str(Path(lib).parent / "dri") if lib else None


def driver_path_problem(driver: str = "swrast") -> tuple[str, str] | None:
    """A driver search path that cannot give `driver`_dri.so. Mesa's loader searches
    LIBGL_DRIVERS_PATH, else LIBGL_DRIVERS_DIR, and only then its default directory
    (src/loader/loader.c loader_open_driver; the variables of src/glx/dri_common.c driOpenDriver)."""
    filename = f"{driver}_dri.so"
    default = default_driver_dir()
    for var in ("LIBGL_DRIVERS_PATH", "LIBGL_DRIVERS_DIR"):
        value = os.environ.get(var)
        if value is None:
            continue
        dirs = [d for d in value.split(":") if d]
        if any(os.path.exists(os.path.join(d, filename)) for d in dirs):
            return None
        missing = [d for d in dirs if not os.path.isdir(d)]
        what = (f"{' and '.join(missing)} does not exist" if missing else f"no {filename} in it") if dirs else "empty"
        fix = f"unset {var}" + (f" (Mesa's drivers are in {default})" if default else "")
        return f"{var}={value}: {what}, and Mesa's loader looks for {filename} only there", fix
    if default and not os.path.exists(os.path.join(default, filename)):
        return f"{default}/{filename} does not exist", f"sudo apt-get install {package_of(filename)}"
    override = os.environ.get("MESA_LOADER_DRIVER_OVERRIDE")
    if override and default and not os.path.exists(os.path.join(default, f"{override}_dri.so")):
        return (f"MESA_LOADER_DRIVER_OVERRIDE={override}: no {override}_dri.so in {default}",
                "unset MESA_LOADER_DRIVER_OVERRIDE")
    return None


# ------------------------------------------------------------------ GL versions

def version_of(text: str) -> tuple[int, int] | None:
    """(major, minor) at the start of a GL_VERSION or GL_SHADING_LANGUAGE_VERSION string."""
    m = re.match(r"\s*(?:OpenGL(?: ES)?(?: GLSL ES)? )?(\d+)\.(\d+)", text or "")
    return (int(m.group(1)), int(m.group(2))) if m else None


def too_old(gl_version: str, glsl_version: str) -> tuple[str, str] | None:
    """The context is older than the shaders need: the cause, with the variable that caps it."""
    gl, glsl = version_of(gl_version), version_of(glsl_version)
    glsl = glsl and (glsl[0], glsl[1] if glsl[1] >= 10 else glsl[1] * 10)     # "3.3" -> (3, 30)
    old = ([f'GL_VERSION "{gl_version}", below 3.3'] if not gl or gl < GL_NEEDED else []) + \
          ([f'GLSL "{glsl_version}", below 3.30'] if not glsl or glsl < GLSL_NEEDED else [])
    if not old:
        return None
    cause = f"the context Mesa gives is {' with '.join(old)} (the shaders are #version 330 core)"
    for var in ("MESA_GL_VERSION_OVERRIDE", "MESA_GLSL_VERSION_OVERRIDE"):
        if os.environ.get(var):
            return f"{cause}: {var}={os.environ[var]} caps it", f"unset {var}"
    return cause, "use a driver with OpenGL 3.3 core (Mesa llvmpipe: libgl1-mesa-dri)"


def glsl_override_problem() -> tuple[str, str] | None:
    """MESA_GLSL_VERSION_OVERRIDE below 330: Mesa then offers no OpenGL 3.3 core context, whatever
    GL version it states (src/mesa/main/version.c compute_version: 3.3 needs GLSLVersion >= 330)."""
    value = os.environ.get("MESA_GLSL_VERSION_OVERRIDE", "")
    m = re.match(r"\s*(\d+)", value)
    if m and int(m.group(1)) < 330:
        return (f"MESA_GLSL_VERSION_OVERRIDE={value}: GLSL {m.group(1)}, below 330, and Mesa offers no OpenGL 3.3 "
                "core context with it", "unset MESA_GLSL_VERSION_OVERRIDE")
    return None


def _string(getter, name: int) -> str:
    value = getter(name)
    return value.decode(errors="replace") if value else ""


def mesa_version(gl_version: str) -> str:
    m = re.search(r"Mesa (\d+\.\d+\.\d+\S*)", gl_version)
    return m.group(1) if m else ""


def threads() -> dict[str, str]:
    """This process's threads: id -> name (/proc/self/task/ID/comm)."""
    out = {}
    try:
        for t in os.listdir("/proc/self/task"):
            with contextlib.suppress(OSError):
                out[t] = Path(f"/proc/self/task/{t}/comm").read_text().strip()
    except OSError:
        pass
    return out


def llvmpipe_threads(before: dict[str, str]) -> int | None:
    """The rasterizer threads started since `before` (threads()): llvmpipe names each
    "llvmpipe-N" from inside the thread (lp_rast.c thread_function, u_thread_setname), so a
    new thread still bearing the process's own name is waited for, a little. Mesa's other
    queues may keep the process's name for good, so the wait also ends once llvmpipe's
    threads have been there, unchanged, for 50 ms."""
    import time

    own = Path("/proc/self/comm").read_text().strip() if os.path.exists("/proc/self/comm") else ""
    new: dict[str, str] = {}
    steady = 0
    for _ in range(500):                 # a second at most, on a loaded machine
        now = {t: name for t, name in threads().items() if t not in before}
        steady = steady + 1 if now == new else 0
        new = now
        if all(name != own for name in new.values()):
            break
        if steady >= 25 and any(name.startswith("llvmpipe-") for name in new.values()):
            break
        time.sleep(0.002)
    started = sum(1 for name in new.values() if name.startswith("llvmpipe-"))
    if not started and any(name.startswith("llvmpipe-") for name in before.values()):
        return None       # a screen open before may have been reused, with its threads: not counted
    return started


# ------------------------------------------------------------------ EGL

class _EGL:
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


def client_extensions() -> list[str]:
    """EGL's client extensions (eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS)); [] without libEGL."""
    try:
        egl = _EGL()
    except Stop:
        return []
    return _string(lambda n: egl.lib.eglQueryString(None, n), EGL_EXTENSIONS).split()


def platforms(extensions: list[str]) -> dict[str, str]:
    """The EGL platforms this libEGL offers -> what each needs."""
    return {name: needs for name, (exts, needs) in PLATFORM_EXTENSIONS.items() if set(exts) & set(extensions)}


def devices() -> list[str]:
    """Each EGL device's extensions (EGL_MESA_device_software: llvmpipe; EGL_EXT_device_drm: a GPU)."""
    try:
        egl = _EGL()
    except Stop:
        return []
    query = egl.proc("eglQueryDevicesEXT", ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                     ctypes.POINTER(ctypes.c_int))
    describe = egl.proc("eglQueryDeviceStringEXT", ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)
    if not query or not describe:
        return []
    found, devs = ctypes.c_int(), (ctypes.c_void_p * 16)()
    if not query(16, devs, ctypes.byref(found)):
        return []
    return [_string(lambda n, d=devs[k]: describe(d, n), EGL_EXTENSIONS) for k in range(found.value)]


def _egl_display(egl: _EGL, platform: str):
    get_display = egl.proc("eglGetPlatformDisplayEXT", ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p,
                           ctypes.POINTER(ctypes.c_int))
    if not get_display:
        raise Stop("client", "eglGetPlatformDisplayEXT is missing: no EGL vendor library answered")
    exts = set(_string(lambda n: egl.lib.eglQueryString(None, n), EGL_EXTENSIONS).split())
    needed = PLATFORM_EXTENSIONS[platform][0]
    if not exts & set(needed):
        raise Stop("client", f"libEGL offers no {' or '.join(needed)}")
    if platform == "surfaceless":
        return get_display(EGL_PLATFORM_SURFACELESS_MESA, None, None)
    query = egl.proc("eglQueryDevicesEXT", ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                     ctypes.POINTER(ctypes.c_int))
    found, devs = ctypes.c_int(), (ctypes.c_void_p * 16)()
    if not query or not query(16, devs, ctypes.byref(found)):
        raise Stop("devices", f"eglQueryDevicesEXT failed: {egl.error()}")
    if found.value < 1:
        raise Stop("devices", "eglQueryDevicesEXT found no EGL device")
    return get_display(EGL_PLATFORM_DEVICE_EXT, devs[0], None)   # glcontext's device_index 0


def _probe_egl(p: Probe, platform: str) -> None:
    egl = _EGL()
    lib = egl.lib
    display = _egl_display(egl, platform)
    if not display:
        raise Stop("display", f"eglGetPlatformDisplayEXT failed: {egl.error()}")
    major, minor = ctypes.c_int(), ctypes.c_int()
    if not lib.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
        raise Stop("initialize", f"eglInitialize failed: {egl.error()}")
    attrs = (ctypes.c_int * 5)(EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE)
    config, count = ctypes.c_void_p(), ctypes.c_int()
    if not lib.eglChooseConfig(display, attrs, ctypes.byref(config), 1, ctypes.byref(count)) or count.value < 1:
        raise Stop("config", f"eglChooseConfig found no OpenGL pbuffer config: {egl.error()}")
    if not lib.eglBindAPI(EGL_OPENGL_API):
        raise Stop("api", f"eglBindAPI(EGL_OPENGL_API) failed: {egl.error()}")
    core = (ctypes.c_int * 7)(EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE)
    before = threads()
    context = lib.eglCreateContext(display, config, None, core)
    failed = None if context else f"eglCreateContext (OpenGL 3.3 core) failed: {egl.error()}"
    if not context:        # what Mesa does give, for the cause: a context with no version asked
        context = lib.eglCreateContext(display, config, None, (ctypes.c_int * 1)(EGL_NONE))
        if not context:
            raise Stop("context", failed)
    try:
        if not lib.eglMakeCurrent(display, None, None, context):
            raise Stop("current", f"eglMakeCurrent (surfaceless) failed: {egl.error()}")
        _read_strings(p, egl.glGetString)
        p.threads = llvmpipe_threads(before)
        lib.eglMakeCurrent(display, None, None, None)
    finally:
        lib.eglDestroyContext(display, context)
    if failed:
        raise Stop("context", failed)
    if too_old(p.gl_version, p.glsl_version):
        raise Stop("version", f"GL_SHADING_LANGUAGE_VERSION {p.glsl_version}")


def _read_strings(p: Probe, glGetString) -> None:
    if glGetString is None:
        raise Stop("current", "no glGetString")
    p.renderer = _string(glGetString, GL_RENDERER)
    p.gl_version = _string(glGetString, GL_VERSION)
    p.glsl_version = _string(glGetString, GL_SHADING_LANGUAGE_VERSION)
    p.mesa_version = mesa_version(p.gl_version)


def probe_egl(platform: str = "device") -> Probe:
    """The EGL `platform` ("device" or "surfaceless") tried up to a current 3.3 core context."""
    return _probe(Probe(f"egl-{platform}"), lambda p: _probe_egl(p, platform))


# ------------------------------------------------------------------ OSMesa

def load_osmesa() -> ctypes.CDLL:
    """libOSMesa by its sonames (Mesa 22 ships .so.8), else ldconfig's name; Stop("load") with the
    first dlerror when none loads."""
    first = None
    for name in ("libOSMesa.so.8", "libOSMesa.so.6", None):
        if name is None:
            from ctypes.util import find_library  # runs ldconfig: only after the sonames failed
            name = find_library("OSMesa")
            if not name:
                break
        try:
            return load_library(name)
        except Stop as e:
            first = first or e
    raise first


def _probe_osmesa(p: Probe) -> None:
    from shadelab.backends.contexts import OSMesaLoader  # contexts imports this module at its top

    lib = load_osmesa()
    lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
    lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
    lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_int]
    lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
    lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
    lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
    if glsl_override_problem():   # OSMesaCreateContextAttribs crashes (SIGSEGV) there with GLSL 1.20 and 1.30
        raise Stop("version", "MESA_GLSL_VERSION_OVERRIDE below 330")
    before = threads()
    context = lib.OSMesaCreateContextAttribs(OSMesaLoader.attributes(core=True), None)
    failed = None if context else "OSMesaCreateContextAttribs (OpenGL 3.3 core) returned NULL"
    if not context:
        context = lib.OSMesaCreateContextAttribs(OSMesaLoader.attributes(core=False), None)
        if not context:
            raise Stop("context", failed)
    buf = (ctypes.c_ubyte * 4)()
    try:
        if not lib.OSMesaMakeCurrent(context, buf, OSMesaLoader.UNSIGNED_BYTE, 1, 1):
            raise Stop("current", "OSMesaMakeCurrent failed")
        address = lib.OSMesaGetProcAddress(b"glGetString")
        _read_strings(p, ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_uint)(address) if address else None)
        p.threads = llvmpipe_threads(before)
    finally:
        lib.OSMesaDestroyContext(context)
    if failed:
        raise Stop("context", failed)
    if too_old(p.gl_version, p.glsl_version):
        raise Stop("version", f"GL_SHADING_LANGUAGE_VERSION {p.glsl_version}")


def probe_osmesa() -> Probe:
    """OSMesa tried up to a current 3.3 core context."""
    return _probe(Probe("osmesa"), _probe_osmesa)


# ------------------------------------------------------------------ causes

def _probe(p: Probe, steps) -> Probe:
    with captured_stderr() as log:
        try:
            steps(p)
            p.ok = True
        except Stop as stop:
            p.step, p.detail = stop.step, stop.detail
    p.log = log
    if not p.ok:
        p.cause, p.fix = explain(p)
    return p


def explain(p: Probe) -> tuple[str, str]:
    """The cause of a probe's failure, from what failed, what Mesa said, and the files and
    variables the failing step depends on; the call's own words where nothing more is known."""
    if p.step == "load":
        return explain_load(p.detail)
    if p.step in ("version", "context"):
        old = glsl_override_problem() or (p.gl_version and too_old(p.gl_version, p.glsl_version))
        if old:
            return old
    if p.step in ("client", "devices"):
        vendor = _vendor_problem()
        if vendor:
            return vendor
    if p.step in ("devices", "initialize", "context") or any("MESA-LOADER" in x for x in p.log):
        path = driver_path_problem()
        if path:
            return path
    said = [x for x in p.log if "MESA-LOADER" in x or "error" in x.lower()]
    cause = p.detail + (f" (Mesa: {said[0]})" if said else "")
    return cause, "run `shadelab doctor` for each way to a context"


def _vendor_problem() -> tuple[str, str] | None:
    """glvnd's libEGL found no Mesa vendor: its JSON (egl_vendor.d) or libEGL_mesa itself."""
    for var in ("__EGL_VENDOR_LIBRARY_FILENAMES", "__EGL_VENDOR_LIBRARY_DIRS"):
        value = os.environ.get(var)
        if value and not any(os.path.exists(x) for x in value.split(":") if x):
            return f"{var}={value}: no such file", f"unset {var}"
    try:
        ctypes.CDLL("libEGL_mesa.so.0")
    except OSError as e:
        return explain_load(f"libEGL_mesa.so.0: {one_line(e)}")
    return None


def failure(platform: str, error: BaseException | None = None) -> ContextError:
    """The ContextError for a `platform` ("egl", "osmesa") whose context did not start: the
    probe of the same steps, run now, names the cause."""
    p = probe_egl("device") if platform == "egl" else probe_osmesa()
    what = "cannot create an EGL context" if platform == "egl" else "cannot create an OSMesa context"
    if p.ok:     # the probe's context started: the failure was past context creation
        detail = one_line(error) if error is not None else "unknown"
        return ContextError(what, f"the context starts, then moderngl failed ({detail})",
                            "run `shadelab doctor`")
    return ContextError(what, p.cause, p.fix)


def one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__
