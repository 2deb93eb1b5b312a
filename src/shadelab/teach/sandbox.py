"""Student code under limits: a child process with a wall-clock and a memory limit.

Whatever compiles and runs a student's GLSL runs in a Worker's child: a process in its own
session (so its own process group), which keeps what its jobs cache (a GL context) from one job
to the next. A job is a function named "module:function" with keyword arguments, both JSON, and
its value is JSON. The parent waits for the reply until the job's deadline and samples the
child's address space (VmSize, proc(5)) while it waits; past either limit it kills the whole
process group with SIGKILL (Mesa's compiler and llvmpipe's threads run no code of ours that could
stop them) and the next job starts a fresh child. RLIMIT_AS, set in the child at BACKSTOP times
the limit, makes an allocation that jumps past the limit between two samples fail at once.

    with Worker(memory_limit=4096) as w:
        outcome = w.run("shadelab.teach.check:check_job", {...}, time_limit=10.0)

outcome.status is "ok" (outcome.value), "error" (a UsageError raised in the child: its message),
or one of the limits, each with its one line (outcome.line):
    "time"    the job ran past its time limit: killed
    "memory"  its address space grew past the memory limit (killed), or an allocation failed
              (MemoryError, std::bad_alloc, LLVM's "out of memory" on its stderr)
    "crash"   the child died by a signal (outcome.signal) or exited without replying

The child is forked when this process has no GL driver mapped, no OpenImageIO thread pool and
one Python thread (the command line: no second start of Python and its imports); otherwise it is
started as `python -m shadelab.teach.sandbox`, since a fork copies another thread's held lock
as held (POSIX fork(): only the calling thread is copied). Either way the child makes its own GL
context. A child outlives no parent: it asks for SIGKILL when its parent's thread ends
(prctl(2) PR_SET_PDEATHSIG), so a Worker should be made and closed by one thread.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import gc
import importlib
import json
import os
import resource
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from dataclasses import dataclass

from shadelab.errors import UsageError

DEFAULT_MEMORY_MB = 4096     # address space, most of it the driver's reservations (docs/student-guide.md)
BACKSTOP = 1.5               # RLIMIT_AS, as a multiple of the memory limit
RECYCLE = 0.75               # a worker whose address space stays past this share of the limit is replaced
HEADROOM_MB = 512            # what a job may add to the worker's address space at its start
POLL_S = 0.02                # how often the parent samples the child's address space
START_LIMIT_S = 60.0         # a worker's start (Python, the GL context): no student code runs yet
MAX_MESSAGE = 16 << 20
STDERR_TAIL = 8192
OUT_OF_MEMORY = ("std::bad_alloc", "out of memory", "Cannot allocate memory", "MemoryError")
GL_LIBRARIES = ("_dri.so", "libgallium", "libLLVM", "libOSMesa", "libEGL_mesa", "libGLX_mesa")
PR_SET_PDEATHSIG = 1         # linux/prctl.h


@dataclass
class Outcome:
    status: str                     # ok | error | time | memory | crash
    value: object = None            # the job's return value (ok)
    error: str = ""                 # the UsageError's message (error)
    seconds: float = 0.0            # from the job's start to its end
    time_limit: float | None = None
    memory_limit: int | None = None  # MB
    signal: str | None = None       # the signal the child died by (crash)
    step: str | None = None         # the last step the job reported (progress())
    done: dict | None = None        # what the job reported with it: its results so far
    peak_mb: float | None = None    # the largest address space seen during the job
    stderr: str = ""                # the end of what the child wrote on stderr during the job

    @property
    def line(self) -> str:
        """One line saying which limit ended the job ("" for ok and error)."""
        if self.status == "time":
            return f"time limit: the check ran past {self.time_limit:g} s"
        if self.status == "memory":
            return f"memory limit: the check needed more than {self.memory_limit} MB of address space"
        if self.status == "crash":
            return (f"crash: the driver died with {self.signal}" if self.signal else
                    "crash: the check's process ended without a verdict")
        return ""

    @property
    def limit(self) -> dict | None:
        """The limit as data: {kind: time|memory|crash, seconds, megabytes, signal, step, line}."""
        if self.status not in ("time", "memory", "crash"):
            return None
        return {"kind": self.status, "seconds": self.time_limit if self.status == "time" else None,
                "megabytes": self.memory_limit if self.status == "memory" else None,
                "signal": self.signal, "step": self.step, "line": self.line}


# ------------------------------------------------------------------ messages: a length, then JSON

def _send(fd: int, obj: object) -> None:
    data = json.dumps(obj).encode()
    view = memoryview(struct.pack("!Q", len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _read_exactly(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        b = os.read(fd, min(left, 1 << 20))
        if not b:
            raise EOFError
        chunks.append(b)
        left -= len(b)
    return b"".join(chunks)


def _recv(fd: int) -> object:
    (n,) = struct.unpack("!Q", _read_exactly(fd, 8))
    if n > MAX_MESSAGE:
        raise EOFError
    return json.loads(_read_exactly(fd, n))


def _resolve(name: str):
    module, _, function = name.partition(":")
    return getattr(importlib.import_module(module), function)


# ------------------------------------------------------------------ the child

_fd: int | None = None        # in a worker's child: the socket to the parent


def progress(step: str, **done) -> None:
    """Tell the parent which step the job is in and what it has found so far (JSON), for the
    verdict of a job a limit ends; nothing outside a worker."""
    if _fd is not None:
        _send(_fd, {"progress": step, "done": done})


def _limit_self(memory_limit: int, tmpdir: str) -> None:
    """In the child, before it runs anything: die with the parent, RLIMIT_AS, no core file,
    default signal handlers, temporary files in the worker's own folder."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    limit = int(memory_limit * BACKSTOP) << 20
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGPIPE):
        signal.signal(sig, signal.SIG_DFL)
    os.environ["TMPDIR"] = tmpdir
    tempfile.tempdir = tmpdir


def _serve(fd: int) -> None:
    """Set up (the first message), say ready, then run jobs until the parent closes the socket."""
    global _fd
    _fd = fd
    setup = _recv(fd)
    try:
        if setup.get("fn"):
            _resolve(setup["fn"])(**setup.get("kwargs", {}))
    except UsageError as e:     # with the most address space it had: a sample may have missed it
        _send(fd, {"error": str(e), "vm_peak": _vm_mb(os.getpid(), "VmPeak")})
        return
    _send(fd, {"ready": os.getpid()})
    while True:
        try:
            job = _recv(fd)
        except EOFError:
            return
        try:
            reply = {"ok": _resolve(job["fn"])(**job.get("kwargs", {}))}
        except UsageError as e:
            reply = {"error": str(e)}
        except MemoryError:
            reply = {"memory": "MemoryError"}
        except Exception:
            reply = {"exception": traceback.format_exc()}
        try:
            _send(fd, reply)
        except (TypeError, ValueError):
            _send(fd, {"exception": traceback.format_exc()})
        if "memory" in reply:
            return


def _child_main(fd: int, memory_limit: int, tmpdir: str) -> None:
    """The child's whole life: it never returns into the caller's code (a fork shares the
    parent's stack above this frame)."""
    status = 0
    try:
        _limit_self(memory_limit, tmpdir)
        _serve(fd)
    except BaseException:
        with contextlib.suppress(BaseException):
            traceback.print_exc()
        status = 70
    finally:
        with contextlib.suppress(BaseException):
            sys.stdout.flush()
            sys.stderr.flush()
        os._exit(status)


# ------------------------------------------------------------------ the parent

def can_fork() -> bool:
    """Whether a fork of this process copies no thread that could hold a lock the child needs:
    no GL driver mapped, no OpenImageIO (its thread pool), one Python thread."""
    if threading.active_count() > 1 or "OpenImageIO" in sys.modules:
        return False
    try:
        with open("/proc/self/maps") as f:
            maps = f.read()
    except OSError:
        return False
    return not any(lib in maps for lib in GL_LIBRARIES)


def _vm_mb(pid: int, field: str = "VmSize") -> float | None:
    """The process's address space now (VmSize, proc(5)), or the most it had (VmPeak); None once
    it has exited."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


class Worker:
    """A child process that runs jobs under a time and a memory limit, kept across jobs and
    replaced after one that hits a limit. memory_limit: MB of address space, refused (UsageError)
    when it leaves less than `headroom` MB above the child's once its setup is done; setup: a
    "module:function" the child runs once before its first job (making its GL context); env:
    variables added to the child's environment; start: "auto", "fork" or "spawn" (a forked child
    starts with this process's address space)."""

    def __init__(self, memory_limit: int = DEFAULT_MEMORY_MB, setup: str | None = None,
                 setup_kwargs: dict | None = None, env: dict | None = None, start: str = "auto",
                 headroom: int = HEADROOM_MB):
        self.memory_limit, self.headroom = int(memory_limit), int(headroom)
        self.setup, self.setup_kwargs = setup, dict(setup_kwargs or {})
        self.env, self.start_method = dict(env or {}), start
        self.pid: int | None = None
        self.method: str | None = None
        self._popen = None
        self._fd: int | None = None
        self._err = None
        self._tmpdir: str | None = None

    def __enter__(self) -> Worker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def alive(self) -> bool:
        return self.pid is not None

    # -- starting and stopping ------------------------------------------------------------
    def start(self) -> None:
        """Start the child and wait until it is ready (its setup done); UsageError when it cannot
        start (its setup's own error, or START_LIMIT_S passed)."""
        self.close()
        self._tmpdir = tempfile.mkdtemp(prefix="shadelab-worker-")
        self._err = tempfile.TemporaryFile(mode="a+b")       # O_APPEND: truncated between jobs
        ours, theirs = socket.socketpair()
        method = self.start_method if self.start_method != "auto" else ("fork" if can_fork() else "spawn")
        try:
            if method == "fork":
                self.pid = self._fork(ours, theirs)
            else:
                self.pid = self._spawn(theirs)
        except BaseException:
            ours.close()
            self.close()
            raise
        finally:
            theirs.close()
        self._fd, self.method = ours.detach(), method
        _send(self._fd, {"fn": self.setup, "kwargs": self.setup_kwargs})
        reply, outcome = self._wait(START_LIMIT_S)
        if reply is None or "ready" not in reply:
            why = reply["error"] if reply else outcome.line if outcome.status != "time" else \
                f"it was not ready after {START_LIMIT_S:g} s"
            said = [x.strip() for x in (outcome.stderr if outcome else "").splitlines() if x.strip()]
            if said:                                 # what the child said last (a traceback's last line)
                why += f" ({said[-1]})"
            peak = max((reply["_peak"] if reply else outcome.peak_mb) or 0.0, (reply or {}).get("vm_peak") or 0.0)
            self.close()
            near = peak > RECYCLE * self.memory_limit or (outcome is not None and outcome.status == "memory")
            where = f" within a memory limit of {self.memory_limit} MB (it reached {peak:.0f} MB)" if near else ""
            raise UsageError(f"the check's worker did not start{where}: {why}")
        vm = _vm_mb(self.pid) or 0.0
        if vm + self.headroom > self.memory_limit:
            self.close()
            raise UsageError(f"a memory limit of {self.memory_limit} MB leaves the check less than {self.headroom} MB: "
                             f"its worker has {vm:.0f} MB of address space before any student code runs")

    def _fork(self, ours, theirs) -> int:
        sys.stdout.flush()
        sys.stderr.flush()
        gc.freeze()          # the collector leaves the parent's objects alone: fewer pages copied on write
        try:
            pid = os.fork()
            if pid == 0:                             # the child: never returns
                try:
                    os.setsid()
                    ours.close()
                    os.dup2(self._err.fileno(), 1)
                    os.dup2(self._err.fileno(), 2)
                    os.environ.update(self.env)
                except BaseException:
                    os._exit(70)
                _child_main(theirs.detach(), self.memory_limit, self._tmpdir)
        finally:
            gc.unfreeze()
        return pid

    def _spawn(self, theirs) -> int:
        """`python -P -m shadelab.teach.sandbox`: -P keeps the working folder (the student's,
        perhaps) off sys.path."""
        fd = theirs.fileno()
        env = {**os.environ, **self.env}
        self._popen = subprocess.Popen(
            [sys.executable, "-P", "-m", "shadelab.teach.sandbox", "--fd", str(fd), "--memory-limit",
             str(self.memory_limit), "--tmpdir", self._tmpdir],
            pass_fds=[fd], start_new_session=True, stdin=subprocess.DEVNULL, stdout=self._err, stderr=self._err,
            env=env)
        return self._popen.pid

    def _kill(self) -> int | None:
        """SIGKILL the child's process group (the child and anything it started), then reap the
        child: its exit status, negative for a signal. The zombie holds the group's id until
        reaped, so the group killed is the child's own."""
        if self.pid is None:
            return None
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.pid, signal.SIGKILL)
        with contextlib.suppress(ProcessLookupError):      # a child killed before its setsid(2) has no group yet
            os.kill(self.pid, signal.SIGKILL)
        if self._popen is not None:
            status = self._popen.wait()
        else:
            _, raw = os.waitpid(self.pid, 0)
            status = os.waitstatus_to_exitcode(raw)
        self.pid, self._popen = None, None
        return status

    def close(self) -> None:
        """Stop the child (if any) and remove what it left: its temporary folder, its stderr."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        self._kill()
        if self._err is not None:
            self._err.close()
            self._err = None
        if self._tmpdir is not None:
            shutil.rmtree(self._tmpdir, ignore_errors=True)
            self._tmpdir = None

    # -- one job ----------------------------------------------------------------------------
    def run(self, fn: str, kwargs: dict, time_limit: float) -> Outcome:
        """Run fn(**kwargs) in the child within time_limit seconds and the memory limit."""
        if not self.alive:
            self.start()
        self._err.truncate(0)
        try:
            _send(self._fd, {"fn": fn, "kwargs": kwargs})
        except OSError:                              # it died between two jobs
            self.close()
            self.start()
            _send(self._fd, {"fn": fn, "kwargs": kwargs})
        reply, outcome = self._wait(time_limit)
        if outcome is not None:
            return outcome
        done = self._outcome("ok", time_limit)
        done.seconds, done.peak_mb = reply.pop("_seconds"), reply.pop("_peak")
        done.step, done.done = reply.pop("_step")
        done.stderr = self._stderr()
        if "ok" in reply:
            done.value = reply["ok"]
        elif "error" in reply:
            done.status, done.error = "error", reply["error"]
        elif "memory" in reply:
            self.close()
            done.status = "memory"
        else:
            self.close()
            raise RuntimeError(f"the check failed in its worker process:\n{reply.get('exception', reply)}")
        if self.alive and (_vm_mb(self.pid) or 0) > RECYCLE * self.memory_limit:
            self.close()                             # the next job starts with a fresh address space
        return done

    def _outcome(self, status: str, time_limit: float) -> Outcome:
        return Outcome(status, time_limit=time_limit, memory_limit=self.memory_limit)

    def _wait(self, time_limit: float) -> tuple[dict | None, Outcome | None]:
        """(the reply, None), or (None, the limit's Outcome) once the child is killed or dead."""
        t0, step = time.monotonic(), (None, None)
        deadline, peak = t0 + time_limit, 0.0
        poller = select.poll()
        poller.register(self._fd, select.POLLIN)
        while True:
            now = time.monotonic()
            vm = _vm_mb(self.pid)
            peak = max(peak, vm or 0.0)
            if vm is not None and vm > self.memory_limit:
                return None, self._ended("memory", time_limit, t0, step, peak, killed=True)
            if now >= deadline:
                return None, self._ended("time", time_limit, t0, step, peak, killed=True)
            if not poller.poll(1000 * min(POLL_S, deadline - now)):
                continue
            try:
                msg = _recv(self._fd)
            except (EOFError, OSError, ValueError):
                return None, self._ended("crash", time_limit, t0, step, peak, killed=False)
            if "progress" in msg:
                step = (msg["progress"], msg.get("done"))
                continue
            msg.update(_seconds=time.monotonic() - t0, _peak=round(max(peak, _vm_mb(self.pid) or 0.0), 1),
                       _step=step)
            return msg, None

    def _ended(self, status: str, time_limit: float, t0: float, step: tuple, peak: float,
               killed: bool) -> Outcome:
        """The child killed (a limit) or found dead (a crash, or a memory error it could not
        report): reap it and say which."""
        code = self._kill()
        out = self._outcome(status, time_limit)
        out.seconds, out.peak_mb = time.monotonic() - t0, round(peak, 1)
        out.step, out.done = step
        out.stderr = self._stderr()
        if not killed:
            if code is not None and code < 0:
                out.signal = signal.Signals(-code).name
            if any(m in out.stderr for m in OUT_OF_MEMORY) or peak > self.memory_limit:
                out.status = "memory"
        self.close()
        return out

    def _stderr(self) -> str:
        """The end of what the child wrote on stderr since the job began."""
        if self._err is None:
            return ""
        size = os.fstat(self._err.fileno()).st_size
        return os.pread(self._err.fileno(), STDERR_TAIL, max(0, size - STDERR_TAIL)).decode(errors="replace")


def run_limited(fn: str, kwargs: dict, time_limit: float, memory_limit: int = DEFAULT_MEMORY_MB,
                setup: str | None = None, setup_kwargs: dict | None = None) -> Outcome:
    """One job in a fresh child: Worker(...).run(fn, kwargs, time_limit), then the child is gone."""
    with Worker(memory_limit, setup, setup_kwargs) as w:
        return w.run(fn, kwargs, time_limit)


def _main(argv: list[str]) -> None:
    """`python -m shadelab.teach.sandbox --fd N --memory-limit MB --tmpdir DIR`: a spawned child."""
    p = argparse.ArgumentParser(prog="python -m shadelab.teach.sandbox")
    p.add_argument("--fd", type=int, required=True)
    p.add_argument("--memory-limit", type=int, required=True)
    p.add_argument("--tmpdir", required=True)
    a = p.parse_args(argv)
    _child_main(a.fd, a.memory_limit, a.tmpdir)


if __name__ == "__main__":
    from shadelab.teach import sandbox  # the module itself, not __main__: progress() reads its _fd

    sandbox._main(sys.argv[1:])
