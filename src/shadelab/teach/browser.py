"""Headless Chromium, the one place that starts it: driven through the DevTools protocol over a
pipe (--remote-debugging-pipe; `Browser`): one browser, several pages, their console messages,
JavaScript results and screenshots, with no network and no extra package; or run once on a
command line (`run`: --dump-dom, --screenshot=FILE). Debian's chromium gives WebGL2 through
ANGLE on SwiftShader (--enable-unsafe-swiftshader). Used by `shadelab playground --measure` and
the tests.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
         "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--hide-scrollbars", "--force-device-scale-factor=1", "--force-color-profile=srgb",
         "--disable-extensions", "--mute-audio"]
IN_FD, OUT_FD = 3, 4          # the pipe ends Chromium reads commands from and writes answers to


def executable() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        raise UsageError("Debian's chromium is needed (apt-get install chromium)")
    return exe


def run(args: list[str], profile: str | Path, timeout: float = 180.0) -> subprocess.CompletedProcess:
    """One headless Chromium run of args (e.g. --dump-dom URL) with FLAGS and its own profile."""
    Path(profile).mkdir(parents=True, exist_ok=True)
    return subprocess.run([executable(), *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=timeout)


# a page's load handler writes data-loaded="yes" on <body> once its images have settled
LOADED = ("new Promise(ok => { const f = () => document.body.dataset.loaded === 'yes' ? ok(1) : setTimeout(f, 50); "
          "f(); })")


class Browser:
    def __init__(self, timeout: float = 60.0):
        self.timeout = timeout
        self.profile = tempfile.TemporaryDirectory(prefix="shadelab-chromium-")
        cmd_r, cmd_w = os.pipe()      # we write commands, chromium reads fd 3
        ans_r, ans_w = os.pipe()      # chromium writes answers on fd 4
        keep = (os.dup(cmd_r), os.dup(ans_w))

        def child_fds():
            os.dup2(keep[0], IN_FD)
            os.dup2(keep[1], OUT_FD)

        self.proc = subprocess.Popen(
            [executable(), *FLAGS, "--remote-debugging-pipe", f"--user-data-dir={self.profile.name}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=child_fds, close_fds=False)
        for fd in (cmd_r, ans_w, *keep):
            os.close(fd)
        self._w, self._r = cmd_w, ans_r
        self._buf = b""
        self._id = 0
        self.events: list[dict] = []
        self.version = self.call("Browser.getVersion")["product"]

    # -- the protocol: JSON messages separated by NUL bytes ----------------------------------
    def _send(self, method: str, params: dict | None = None, session: str | None = None) -> int:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        return self._id

    def _receive(self, deadline: float) -> dict:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._r], [], [], left)[0]:
                raise TimeoutError("chromium did not answer in time")
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float | None = None) -> dict:
        i = self._send(method, params, session)
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            m = self._receive(deadline)
            if m.get("id") == i:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error'].get('message')}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method: str, session: str, timeout: float | None = None) -> dict:
        deadline = time.monotonic() + (timeout or self.timeout)
        for k, m in enumerate(self.events):
            if m.get("method") == method and m.get("sessionId") == session:
                return self.events.pop(k)
        while True:
            m = self._receive(deadline)
            if m.get("method") == method and m.get("sessionId") == session:
                return m
            self.events.append(m)

    def open(self, url: str, width: int = 1280, height: int = 900) -> Page:
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        page = Page(self, target, session)
        for domain in ("Runtime", "Log", "Page"):
            self.call(f"{domain}.enable", session=session)
        self.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1,
                                                         "mobile": False}, session=session)
        self.call("Page.navigate", {"url": url}, session=session)
        self.wait_event("Page.loadEventFired", session)
        return page

    def close(self) -> None:
        try:
            self.call("Browser.close", timeout=10)
        except Exception:   # noqa: BLE001 - the browser may already be gone
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._w, self._r):
            try:
                os.close(fd)
            except OSError:
                pass
        self.profile.cleanup()

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Page:
    def __init__(self, browser: Browser, target: str, session: str):
        self.browser, self.target, self.session = browser, target, session

    def evaluate(self, expression: str, timeout: float | None = None):
        """The value of a JavaScript expression (a Promise is awaited); raises on an exception."""
        r = self.browser.call("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                                   "returnByValue": True}, self.session, timeout)
        if "exceptionDetails" in r:
            d = r["exceptionDetails"]
            raise RuntimeError(f"JavaScript: {d.get('exception', {}).get('description') or d.get('text')}")
        return r["result"].get("value")

    def screenshot(self, width: int, height: int) -> bytes:
        """PNG of the top-left width x height CSS pixels."""
        r = self.browser.call("Page.captureScreenshot", {
            "format": "png", "fromSurface": True,
            "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1}}, self.session)
        return base64.b64decode(r["data"])

    def console(self) -> list[tuple[str, str]]:
        """(level, text) of every console message, uncaught exception and browser log entry so far."""
        out = []
        for m in self.browser.events:
            if m.get("sessionId") != self.session:
                continue
            p = m.get("params", {})
            if m.get("method") == "Runtime.consoleAPICalled":
                out.append((p.get("type", ""), " ".join(str(a.get("value", a.get("description", "")))
                                                        for a in p.get("args", []))))
            elif m.get("method") == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append(("exception", d.get("exception", {}).get("description") or d.get("text", "")))
            elif m.get("method") == "Log.entryAdded":
                e = p.get("entry", {})
                out.append((e.get("level", ""), e.get("text", "")))
        return out

    def close(self) -> None:
        self.browser.call("Target.closeTarget", {"targetId": self.target})


def png_pixels(data: bytes):
    """(H, W, 3) uint8 of a PNG held in memory (OpenImageIO through a scratch file)."""
    import OpenImageIO as oiio

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "shot.png"
        path.write_bytes(data)
        buf = oiio.ImageBuf(str(path))
        return np.asarray(buf.get_pixels(oiio.UINT8))[..., :3].copy()
