"""SIGTERM and SIGINT end a command by unwinding it (Terminated), except where native code must finish first.

CPython runs a signal's Python handler between two bytecodes of the main thread. A handler that
raises there can leave native state half made: an exception raised while an extension module
initialises aborts the process (nanobind's enum_create turns it into a "critical error" and
abort()), and an OpenImageIO ImageOutput left open is closed by its destructor later, where
libpng reports the missing image data on stderr. So the handler defers:

- inside `uninterrupted()` the signal is kept and raised as the outermost block ends;
- during an import it is sent again a moment later, until the import has finished.

A second signal while the first unwinds is ignored.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator
from types import FrameType

from shadelab.errors import Terminated

SIGNALS = (signal.SIGTERM, signal.SIGINT)
RETRY_S = 0.01           # how soon a signal that arrived during an import is sent again

_depth = 0               # uninterrupted() blocks open in the main thread
_pending: int | None = None


def _importing(frame: FrameType | None) -> bool:
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def _unwind(signum: int) -> None:
    global _pending
    _pending = None
    for sig in SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    raise Terminated(signum)


def handle(signum: int, frame: FrameType | None) -> None:
    """The handler main() installs for SIGNALS."""
    global _pending
    if _depth:
        _pending = signum
    elif _importing(frame):
        threading.Timer(RETRY_S, os.kill, (os.getpid(), signum)).start()
    else:
        _unwind(signum)


@contextlib.contextmanager
def uninterrupted() -> Iterator[None]:
    """A block that native code must finish: a signal arriving in it is raised when it ends (in the
    main thread, where handlers run; elsewhere the block is plain)."""
    global _depth
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        if not _depth and _pending is not None:
            _unwind(_pending)
