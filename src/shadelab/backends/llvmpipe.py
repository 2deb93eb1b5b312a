"""llvmpipe's rasterizer threads, counted: the threads a context started, by the names llvmpipe
gives them ("llvmpipe-N", set from inside each thread: lp_rast.c thread_function,
u_thread_setname). `shadelab doctor` sets them against the cores.
"""

from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path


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


def started_since(before: dict[str, str]) -> int | None:
    """The rasterizer threads started since `before` (threads()). A new thread still bearing the
    process's own name has not named itself yet and is waited for, a little. Mesa's other
    queues may keep the process's name for good, so the wait also ends once llvmpipe's threads
    have been there, unchanged, for 50 ms. None where a screen open before may have been reused,
    with its threads (they are not counted)."""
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
        return None
    return started
