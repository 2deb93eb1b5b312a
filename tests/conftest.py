"""Fixtures and hooks for the whole suite; the helpers tests import are in helpers.py."""

from __future__ import annotations

import ctypes.util
import os
import platform
import sys
import time

import pytest
from hypothesis import settings

from shadelab.qa import summary

# Fixed seeds everywhere by default, on a laptop as in CI: `scripts/test` gives the same verdict
# every run. Random exploration is asked for: `scripts/test --hypothesis-profile=explore` (or
# SHADELAB_EXPLORE=1); what it finds is kept as an @example once fixed.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("explore", deadline=None, print_blob=True)
settings.load_profile("explore" if os.environ.get("SHADELAB_EXPLORE") else "ci")


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium per test module (shadelab.teach.browser, the one launcher)."""
    from shadelab.teach.browser import Browser
    with Browser() as b:
        yield b


@pytest.fixture(scope="module")
def page_url(tmp_path_factory):
    """The playground, written once per module: its file:// URL."""
    from shadelab.teach import playground as PG
    return PG.write(tmp_path_factory.mktemp("playground") / "playground.html").as_uri()


_WORKERS_IMAGE_MODE: dict = {}     # under pytest-xdist: what the worker that ran test_images chose
_WORKERS_IMAGE_ROWS: list = []     # ... and its report rows


def pytest_addoption(parser):
    parser.addoption("--summary", metavar="FILE", default=None,
                     help="the image run's Markdown summary (default: appended to $GITHUB_STEP_SUMMARY when set)")


def _image_mode_here() -> dict:
    """{"mode", "why"} if test_images ran in this process and chose, else {}."""
    return getattr(sys.modules.get("test_images"), "IMAGE_MODE", None) or {}


def _image_rows_here() -> list:
    """The report rows of test_images in this process."""
    return list(getattr(sys.modules.get("test_images"), "_rows", None) or [])


def pytest_sessionfinish(session):
    """A pytest-xdist worker hands its image mode and rows to the controller, which prints them."""
    out = getattr(session.config, "workeroutput", None)
    if out is not None and _image_mode_here():
        out["image_mode"] = dict(_image_mode_here())
        out["image_rows"] = _image_rows_here()


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    _WORKERS_IMAGE_MODE.update(getattr(node, "workeroutput", {}).get("image_mode") or {})
    _WORKERS_IMAGE_ROWS.extend(getattr(node, "workeroutput", {}).get("image_rows") or [])


def pytest_terminal_summary(terminalreporter, config):
    """Which thresholds the image tests judged with (exact or portable), and why; the Markdown
    summary (--summary FILE or $GITHUB_STEP_SUMMARY) and, under GitHub Actions, one ::error line
    per failing reference (shadelab.qa.summary)."""
    if getattr(config, "workeroutput", None) is not None:
        return
    seed = getattr(config.option, "randomly_seed", None)
    if config.pluginmanager.has_plugin("randomly") and seed is not None:    # pytest-randomly's order
        terminalreporter.write_line(f"test order: random, seed {seed} (again: --randomly-seed={seed}; "
                                    f"in file order: -p no:randomly)")
    chosen = _image_mode_here() or _WORKERS_IMAGE_MODE
    if not chosen:
        return
    terminalreporter.write_line(f"image tests: {chosen['mode']} mode ({chosen['why']})")
    rows = _image_rows_here() or _WORKERS_IMAGE_ROWS
    if not rows:
        return
    written = summary.write(rows, config.getoption("--summary"), "shadelab image tests", chosen["mode"],
                            chosen["why"])
    if written:
        terminalreporter.write_line(f"image tests: summary in {written}")
    if summary.in_actions():
        for line in summary.annotations(rows):
            terminalreporter.write_line(line)


# ------------------------------------------------------------------ the layers
# Each test module or test writes its layer: `pytestmark = pytest.mark.process` where the whole
# module is one, `@pytest.mark.slow` on a test. pyproject.toml registers the marks and says what
# each promises; process, browser and image imply slow, so the inner loop, `scripts/test -m "not
# slow"`, runs none of them.
#
# The marks are tested, not guessed: while a test runs, what it does is recorded, and a test that
# does more than its marks say fails.
#   it, or a fixture it uses, starts a process    -> process   (an audit hook, PEP 578, on the
#                                                               events below: no call is patched)
#   that process is Chromium                      -> browser   (shadelab.teach.browser starts it)
#   its setup and call take a second of CPU time  -> slow      (this process's, every thread's)
# A process that the standard library starts to look something up (ctypes.util.find_library:
# ldconfig, gcc; platform.processor: uname -p, whose answer it keeps) is not the test's. A test
# that imports a module new to this process is not timed: the import is a cost of the process,
# paid by whichever test comes first.
IMPLY_SLOW = ("process", "browser", "image")
UNIT_CPU_S = 1.0              # the unit layer's promise: nothing of a second (scripts/test)
SPAWNS = frozenset({"subprocess.Popen", "os.posix_spawn", "os.posix_spawnp", "os.exec", "os.spawn", "os.fork",
                    "os.forkpty", "os.system"})
WATCHED = SPAWNS | {"import"}
CHROMIUM = {"chromium", "chromium-browser"}   # the names shadelab.teach.browser.executable() looks for
LOOKUPS = {ctypes.util.__file__, platform.__file__}

_recording: list[set] = []    # what the test being run, and each fixture being set up, did so far
_fixture_did: dict = {}       # fixturedef -> what its setup did (a module's fixture is set up once)
_DID = pytest.StashKey[set]()
_CPU = pytest.StashKey[float]()


def _program(event: str, args: tuple) -> str:
    """The file name of the program an audit event starts ("" for a fork or a shell line)."""
    if event == "subprocess.Popen":       # (executable, args, cwd, env)
        exe, argv = args[0], args[1]
        first = argv if isinstance(argv, (str, bytes, os.PathLike)) else (list(argv) or [""])[0]
        return os.path.basename(os.fsdecode(exe if exe is not None else first))
    if event in ("os.posix_spawn", "os.posix_spawnp", "os.exec", "os.spawn"):
        return os.path.basename(os.fsdecode(args[0] if event != "os.spawn" else args[1]))
    return ""


def _in_lookup() -> bool:
    frame = sys._getframe(2)
    while frame is not None:
        if frame.f_code.co_filename in LOOKUPS:
            return True
        frame = frame.f_back
    return False


def _audit(event: str, args: tuple) -> None:
    if event not in WATCHED or not _recording:
        return
    if event == "import":
        did = "import"
    elif _in_lookup():
        return
    else:
        name = _program(event, args)
        did = f"browser:{name}" if name in CHROMIUM else f"process:{name or event}"
    for record in _recording:
        record.add(did)


sys.addaudithook(_audit)


def _stop(record: set | None) -> None:
    for i, r in enumerate(_recording):
        if r is record:
            del _recording[i]
            return


def pytest_collection_modifyitems(config, items):
    for item in items:
        if not item.get_closest_marker("slow") and any(item.get_closest_marker(m) for m in IMPLY_SLOW):
            item.add_marker("slow")


@pytest.hookimpl(wrapper=True)
def pytest_fixture_setup(fixturedef, request):
    record: set = set()
    _recording.append(record)
    try:
        return (yield)
    finally:
        _stop(record)
        _fixture_did.setdefault(fixturedef, set()).update(record)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_setup(item):
    item.stash[_DID] = record = set()
    _recording.append(record)
    item.stash[_CPU] = time.process_time()
    return (yield)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    result = yield                # a test that failed or skipped raised: its marks are not judged
    cpu = time.process_time() - item.stash[_CPU]
    own = item.stash[_DID]
    did = set(own)
    for defs in item._fixtureinfo.name2fixturedefs.values():
        for fixturedef in defs:
            did |= _fixture_did.get(fixturedef, set())
    wrong = []
    for layer in ("process", "browser"):
        started = sorted(what.partition(":")[2] for what in did if what.startswith(layer + ":"))
        if started and not item.get_closest_marker(layer):
            wrong.append(f"it started {', '.join(started)}, and it is not marked {layer}")
    if not item.get_closest_marker("slow") and "import" not in own and cpu >= UNIT_CPU_S:
        wrong.append(f"it took {cpu:.1f} s of CPU time, and it is not marked slow")
    if wrong:
        pytest.fail(f"{item.nodeid}: its marks do not say what it does: " + "; ".join(wrong)
                    + " (tests/conftest.py, the layers)", pytrace=False)
    return result


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item, nextitem):
    _stop(item.stash.get(_DID, None))
    return (yield)
