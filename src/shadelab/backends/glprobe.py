"""Each way to a headless GL context on Mesa, tried step by step, and when one fails, its real
cause: the library dlopen() refused and dlerror()'s words, the EGL error code by name, a driver
path that does not exist, the GL and GLSL versions of the context Mesa does give.

    probe_egl("device") / probe_egl("surfaceless") / probe_osmesa() -> Probe
    failure("egl" | "osmesa") -> ContextError   (what contexts.py raises when a context fails)

glcontext (moderngl's EGL loader) takes the EGL device platform, device 0, and asks for a 3.3
core context (glcontext/egl.cpp meth_create_context); probe_egl("device") takes the same steps,
so its cause is the cause of that failure. Mesa prints what its loader could not open on stderr
(src/egl/main/egllog.c _eglLog); those lines are captured (captured_stderr) and kept as the
probe's log, so that a failure prints one line rather than Mesa's four and ours. The calls
themselves are shadelab.backends.native's; the threads a context starts are counted by
shadelab.backends.llvmpipe.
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

from shadelab.backends import llvmpipe, native
from shadelab.backends.native import Stop, one_line
from shadelab.backends.packages import package_of
from shadelab.errors import UsageError

GLSL_NEEDED = (3, 30)        # the shaders are #version 330 core (glsl/)
GL_NEEDED = (3, 3)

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


# ------------------------------------------------------------------ libraries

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


def mesa_version(gl_version: str) -> str:
    m = re.search(r"Mesa (\d+\.\d+\.\d+\S*)", gl_version)
    return m.group(1) if m else ""


# ------------------------------------------------------------------ EGL

def _probe_egl(p: Probe, platform: str) -> None:
    egl = native.EGL()
    lib = egl.lib
    display = native.platform_display(egl, platform)
    if not display:
        raise Stop("display", f"eglGetPlatformDisplayEXT failed: {egl.error()}")
    major, minor = ctypes.c_int(), ctypes.c_int()
    if not lib.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
        raise Stop("initialize", f"eglInitialize failed: {egl.error()}")
    attrs = (ctypes.c_int * 5)(native.EGL_SURFACE_TYPE, native.EGL_PBUFFER_BIT,
                              native.EGL_RENDERABLE_TYPE, native.EGL_OPENGL_BIT, native.EGL_NONE)
    config, count = ctypes.c_void_p(), ctypes.c_int()
    if not lib.eglChooseConfig(display, attrs, ctypes.byref(config), 1, ctypes.byref(count)) or count.value < 1:
        raise Stop("config", f"eglChooseConfig found no OpenGL pbuffer config: {egl.error()}")
    if not lib.eglBindAPI(native.EGL_OPENGL_API):
        raise Stop("api", f"eglBindAPI(EGL_OPENGL_API) failed: {egl.error()}")
    core = (ctypes.c_int * 7)(native.EGL_CONTEXT_MAJOR_VERSION, 3, native.EGL_CONTEXT_MINOR_VERSION, 3,
                              native.EGL_CONTEXT_OPENGL_PROFILE_MASK, native.EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              native.EGL_NONE)
    before = llvmpipe.threads()
    context = lib.eglCreateContext(display, config, None, core)
    failed = None if context else f"eglCreateContext (OpenGL 3.3 core) failed: {egl.error()}"
    if not context:        # what Mesa does give, for the cause: a context with no version asked
        context = lib.eglCreateContext(display, config, None, (ctypes.c_int * 1)(native.EGL_NONE))
        if not context:
            raise Stop("context", failed)
    try:
        if not lib.eglMakeCurrent(display, None, None, context):
            raise Stop("current", f"eglMakeCurrent (surfaceless) failed: {egl.error()}")
        _read_strings(p, egl.glGetString)
        p.threads = llvmpipe.started_since(before)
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
    p.renderer = native.string(glGetString, native.GL_RENDERER)
    p.gl_version = native.string(glGetString, native.GL_VERSION)
    p.glsl_version = native.string(glGetString, native.GL_SHADING_LANGUAGE_VERSION)
    p.mesa_version = mesa_version(p.gl_version)


def probe_egl(platform: str = "device") -> Probe:
    """The EGL `platform` ("device" or "surfaceless") tried up to a current 3.3 core context."""
    return _probe(Probe(f"egl-{platform}"), lambda p: _probe_egl(p, platform))


# ------------------------------------------------------------------ OSMesa

def _probe_osmesa(p: Probe) -> None:
    lib = native.load_osmesa()
    if glsl_override_problem():   # OSMesaCreateContextAttribs crashes (SIGSEGV) there with GLSL 1.20 and 1.30
        raise Stop("version", "MESA_GLSL_VERSION_OVERRIDE below 330")
    before = llvmpipe.threads()
    context = lib.OSMesaCreateContextAttribs(native.osmesa_attributes(core=True), None)
    failed = None if context else "OSMesaCreateContextAttribs (OpenGL 3.3 core) returned NULL"
    if not context:
        context = lib.OSMesaCreateContextAttribs(native.osmesa_attributes(core=False), None)
        if not context:
            raise Stop("context", failed)
    buf = (ctypes.c_ubyte * 4)()
    try:
        if not lib.OSMesaMakeCurrent(context, buf, native.GL_UNSIGNED_BYTE, 1, 1):
            raise Stop("current", "OSMesaMakeCurrent failed")
        address = lib.OSMesaGetProcAddress(b"glGetString")
        _read_strings(p, ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_uint)(address) if address else None)
        p.threads = llvmpipe.started_since(before)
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
