"""Reliability: every write checked whole (a full disk, a file-size limit), temporaries made only
when the image is ready and removed on SIGTERM and SIGINT, stale ones of killed runs removed by
the next write (a live writer's kept), scene files that are not regular files, concurrent runs."""

from __future__ import annotations

import fcntl
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from shadelab.output import files

from helpers import first_line, read_png, render, run_cli


def popen(*args, **kw):
    e = dict(os.environ)
    e.pop("PYOPENGL_PLATFORM", None)
    return subprocess.Popen([sys.executable, "-m", "shadelab", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=e, **kw)


def errors_only(stderr: str) -> list:
    """The lines of stderr that are not `shadelab: warning:` lines."""
    return [line for line in stderr.splitlines() if not line.startswith("shadelab: warning: ")]


def temporaries(folder: Path) -> list:
    return sorted(p.name for p in folder.iterdir() if files.is_temporary_name(p.name))


def wait_for(predicate, timeout=60.0, step=0.01):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return True
        time.sleep(step)
    return False


# ------------------------------------------------------------------ a full disk

# each writes more than 16 KiB: the 8-bit and float images, a GIF and an MP4 sweep, a text file
FULL = [("render", "specular", "--size", "1024x1024", "-o", "{d}/big.png"),
        ("render", "specular", "--size", "512x512", "-o", "{d}/big.exr"),
        ("render", "specular", "--size", "1024x1024", "-o", "{d}/big.tif"),
        ("render", "sphere", "--size", "128x128", "--sweep-angle", "0:360:10", "-o", "{d}/spin.gif"),
        ("render", "sphere", "--size", "256x256", "--sweep-angle", "0:360:10", "-o", "{d}/spin.mp4"),
        ("render", "specular", "--size", "1024x1024", "--sweep-angle", "0:20:10", "-o", "{d}/f%03d.png"),
        ("playground", "-o", "{d}/page.html")]


def check_refused_write(r, folder: Path, keep=()):
    lines = errors_only(r.stderr)
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and lines[0].startswith("shadelab: error: cannot write "), r.stderr
    assert "Traceback" not in r.stderr
    left = sorted(p.name for p in folder.iterdir() if p.name not in keep)
    # a frame pattern keeps the frames that were written whole before the disk filled
    assert all(not files.is_temporary_name(n) for n in left) and all(n.startswith("f") for n in left), left
    for n in left:
        assert read_png(folder / n).shape == (1024, 1024, 3)


@pytest.fixture
def tmpfs(tmp_path):
    d = tmp_path / "full"
    d.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(d)], capture_output=True, text=True)
    if r.returncode != 0:     # the file-size limit below runs everywhere; this needs mount(2)
        pytest.skip(f"mount -t tmpfs refused here: {r.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", str(d)], check=True)


@pytest.mark.process
@pytest.mark.parametrize("args", FULL, ids=lambda a: Path(a[-1]).name)
def test_a_full_disk_fails_the_write_and_publishes_nothing(tmpfs, args):
    r = run_cli(*(a.format(d=tmpfs) for a in args))
    check_refused_write(r, tmpfs)
    assert "no space left on device" in r.stderr.lower(), r.stderr


@pytest.mark.process
@pytest.mark.parametrize("args", FULL, ids=lambda a: Path(a[-1]).name)
def test_a_file_size_limit_fails_the_write_and_publishes_nothing(tmp_path, args):
    # RLIMIT_FSIZE (ulimit -f): a write past 16 KiB fails with EFBIG (Python ignores SIGXFSZ)
    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (16384, 16384))
    e = dict(os.environ)
    e.pop("PYOPENGL_PLATFORM", None)
    r = subprocess.run([sys.executable, "-m", "shadelab", *(a.format(d=tmp_path) for a in args)],
                       capture_output=True, text=True, env=e, preexec_fn=limit, timeout=300)
    check_refused_write(r, tmp_path)


@pytest.mark.process
def test_an_earlier_file_survives_a_full_disk(tmpfs):
    out = tmpfs / "o.png"
    assert run_cli("render", "sphere", "--size", "32x32", "-o", out).returncode == 0
    before = out.read_bytes()
    r = run_cli("render", "specular", "--size", "1024x1024", "-o", out)
    check_refused_write(r, tmpfs, keep=("o.png",))
    assert out.read_bytes() == before


@pytest.mark.process
@pytest.mark.parametrize("name", ["a.png", "a.gif", "a.mp4", "a.txt"])
def test_verify_finds_a_file_cut_short(tmp_path, name):
    """The checks after close: a file that lost its end does not pass."""
    path = tmp_path / name
    if name.endswith(".txt"):
        path.write_text("hello\n")
        files.verify(path, 6)
        with pytest.raises(OSError, match="3 of 6 bytes"):
            path.write_text("hel")
            files.verify(path, 6)
        return
    if name.endswith(".png"):
        assert run_cli("render", "sphere", "--size", "32x32", "-o", path).returncode == 0
    else:
        assert run_cli("render", "sphere", "--size", "32x32", "--sweep-angle", "0:30:10", "-o", path).returncode == 0
    files.verify(path)
    data = path.read_bytes()
    for cut in (1, 7, len(data) // 2):
        path.write_bytes(data[:-cut])
        with pytest.raises(OSError, match="cut short"):
            files.verify(path)


def test_oiio_errors_are_one_line():
    assert files._oiio_error("Write error at position 1\nWrite error at position 2\n") == "Write error at position 1"


# ------------------------------------------------------------------ temporaries made when the image is ready

@pytest.mark.process
def test_no_temporary_exists_while_rendering(tmp_path, monkeypatch):
    """The single render's and the animation's temporaries are made after the render: SIGKILL
    during rendering leaves nothing behind."""
    from shadelab.backends import get_backend
    from shadelab.cli import main as cli

    gl = get_backend("gl")
    seen = []
    original = type(gl).render

    def looking(self, frame, float_target=False):
        seen.append(sorted(p.name for p in tmp_path.iterdir()))
        return original(self, frame, float_target)

    monkeypatch.setattr(type(gl), "render", looking)
    assert cli.main(["render", "sphere", "--size", "32x32", "-o", str(tmp_path / "a.png")]) == 0
    assert seen == [[]]
    seen.clear()
    assert cli.main(["render", "sphere", "--size", "32x32", "--sweep-angle", "0:30:10",
                     "-o", str(tmp_path / "b.mp4")]) == 0
    assert seen[0] == ["a.png"]                   # the first frame renders before the MP4's temporary


def rendering(tmp_path):
    """A render of a few seconds, returned once it renders: the scene's warnings are printed
    (on stderr) just before the backend starts."""
    p = popen("render", "specular", "--backend", "numpy", "--size", "2048x2048", "-o", tmp_path / "a.png")
    assert first_line(p.stderr).startswith("shadelab: warning: ")
    time.sleep(0.2)
    return p


@pytest.mark.process
def test_sigkill_during_a_render_leaves_nothing(tmp_path):
    p = rendering(tmp_path)
    p.kill()
    p.communicate()
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ signals

@pytest.mark.process
@pytest.mark.parametrize("sig,status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_a_sweep_removes_the_temporary(tmp_path, sig, status):
    out = tmp_path / "spin.mp4"
    p = popen("render", "sphere", "--size", "128x128", "--sweep-angle", "0:360:0.05", "-o", out)
    assert wait_for(lambda: temporaries(tmp_path)), p.communicate()
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == status, err
    assert err.splitlines() == [f"shadelab: interrupted by {signal.Signals(sig).name}"], err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
@pytest.mark.parametrize("sig,status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_a_render_leaves_nothing(tmp_path, sig, status):
    p = rendering(tmp_path)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == status, err
    assert errors_only(err) == [f"shadelab: interrupted by {signal.Signals(sig).name}"], err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
def test_sigterm_while_the_png_is_written_removes_the_temporary(tmp_path):
    """8192x8192 PNG: OpenImageIO takes a second or more to encode it; the signal is handled as
    soon as the write returns to Python, and the temporary goes."""
    p = popen("render", "sphere", "--size", "8192x8192", "-o", tmp_path / "a.png")
    assert wait_for(lambda: temporaries(tmp_path), timeout=120, step=0.002), p.communicate()
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 143, err
    assert errors_only(err) == ["shadelab: interrupted by SIGTERM"], err     # libpng says nothing of an open file
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def handled():
    """shadelab.interrupts.handle for SIGTERM and SIGINT in this process, for one test."""
    from shadelab import interrupts
    before = {sig: signal.signal(sig, interrupts.handle) for sig in interrupts.SIGNALS}
    yield interrupts
    for sig, handler in before.items():
        signal.signal(sig, handler)


def test_a_signal_inside_an_uninterrupted_block_unwinds_as_the_block_ends(handled):
    from shadelab.errors import Terminated
    reached = []
    with pytest.raises(Terminated) as e:
        with handled.uninterrupted():
            with handled.uninterrupted():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                reached.append("inner")
            reached.append("outer")
    assert reached == ["inner", "outer"] and e.value.signum == signal.SIGINT
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN      # a second signal is ignored while it unwinds


def test_a_signal_during_an_import_is_raised_after_the_import(handled, tmp_path, monkeypatch):
    """An exception raised inside a module's initialisation can abort the process (nanobind's
    enum_create): the handler sends the signal again until no import is running."""
    from shadelab.errors import Terminated
    (tmp_path / "slow_module.py").write_text(
        "import os, signal, time\nos.kill(os.getpid(), signal.SIGTERM)\ntime.sleep(0.1)\nDONE = True\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(Terminated):
        import slow_module
        assert slow_module.DONE
        time.sleep(1.0)
        raise AssertionError("the signal was lost")
    assert sys.modules["slow_module"].DONE


# ------------------------------------------------------------------ stale temporaries

def stale(folder: Path, name: str, age: float = 60.0, mode: int = 0o600) -> Path:
    p = folder / name
    p.write_bytes(b"partial")
    p.chmod(mode)
    t = time.time() - age
    os.utime(p, (t, t))
    return p


@pytest.mark.process
def test_a_killed_sweeps_temporary_is_removed_by_the_next_write(tmp_path):
    p = popen("render", "sphere", "--size", "128x128", "--sweep-angle", "0:360:0.05", "-o", tmp_path / "spin.mp4")
    assert wait_for(lambda: temporaries(tmp_path)), p.communicate()
    p.kill()                                      # SIGKILL: no handler runs
    p.communicate()
    left = temporaries(tmp_path)
    assert len(left) == 1 and (tmp_path / left[0]).stat().st_mode & 0o777 == 0o600
    time.sleep(files.STALE_AFTER_S)               # older than a temporary being made now
    r = run_cli("render", "sphere", "--size", "32x32", "-o", tmp_path / "next.png")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["next.png"]


@pytest.mark.process
def test_only_our_stale_temporaries_go(tmp_path):
    """Removed: our naming, our user, mode 0600, unlocked, older than STALE_AFTER_S. Kept: a live
    writer's (it holds its flock), a young one, another mode, another name."""
    gone = [stale(tmp_path, ".a.png.abcd1234.png"), stale(tmp_path, ".b.mp4.x_y_z_09.mp4"),
            stale(tmp_path, ".Makefile.abcdefgh")]
    kept = [stale(tmp_path, ".young.png.abcd1234.png", age=-60.0),    # young however long the render takes to start
            stale(tmp_path, ".shared.png.abcd1234.png", mode=0o644),
            stale(tmp_path, ".c.png.abcd1234.tif"),                  # NAME does not end in .tif
            stale(tmp_path, ".c.png.abcd123.png"),                   # 7 random characters
            stale(tmp_path, "a.png.abcd1234.png"),                   # no leading dot
            stale(tmp_path, ".notes.txt"), stale(tmp_path, "keep.png")]
    live = stale(tmp_path, ".live.png.livelock.png")
    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, os, sys, time\n"
        f"fd = os.open({str(live)!r}, os.O_RDONLY)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\n"
        "print('locked', flush=True)\n"
        "time.sleep(60)\n")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "locked\n"
        r = run_cli("render", "sphere", "--size", "32x32", "-o", tmp_path / "new.png")
        assert r.returncode == 0, r.stderr
        assert not any(p.exists() for p in gone)
        assert all(p.exists() for p in kept + [live])
    finally:
        holder.kill()
        holder.communicate()


@pytest.mark.process
def test_a_concurrent_sweeps_live_temporary_is_kept(tmp_path):
    """A sweep streams into its locked temporary; another run writing into the folder meanwhile
    leaves it, and the sweep publishes a whole MP4."""
    import imageio.v2 as iio

    out = tmp_path / "spin.mp4"
    p = popen("render", "sphere", "--size", "64x64", "--sweep-angle", "0:360:2", "-o", out)
    assert wait_for(lambda: temporaries(tmp_path)), p.communicate()
    live = temporaries(tmp_path)
    t = time.time() - 60                          # older than STALE_AFTER_S: only the lock keeps it
    os.utime(tmp_path / live[0], (t, t))
    r = run_cli("render", "sphere", "--size", "32x32", "-o", tmp_path / "other.png")
    assert r.returncode == 0, r.stderr
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    assert sorted(q.name for q in tmp_path.iterdir()) == ["other.png", "spin.mp4"]
    assert sum(1 for _ in iio.get_reader(out)) == 180


def test_the_temporary_holds_its_lock_while_it_is_written(tmp_path):
    with files.atomic(tmp_path / "x.txt") as tmp:
        fd = os.open(tmp, os.O_RDONLY)
        with pytest.raises(BlockingIOError):
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.close(fd)
        tmp.write_text("x")
    assert (tmp_path / "x.txt").read_text() == "x" and files._live == set()


def test_a_signal_handled_at_any_bytecode_of_atomic_leaves_no_temporary(tmp_path):
    """CPython runs a signal's Python handler between two bytecodes of the main thread, whichever
    thread the kernel gave the signal to (llvmpipe's, OpenImageIO's: blocking it in the main
    thread does not hold it back). The handler raising there (as shadelab's does) at each bytecode
    of shadelab.output.files on the way into atomic()'s block in turn, and shadelab.cli.main's
    clean-up after it, leave no file behind (a library call counts as one step)."""
    import sys

    class Signal(BaseException):
        pass

    def run_until(k):
        count = [0]

        def trace(frame, event, arg):
            if frame.f_code.co_filename != files.__file__:
                return None
            frame.f_trace_opcodes = True
            if event == "opcode":
                count[0] += 1
                if count[0] == k:
                    raise Signal
            return trace

        sys.settrace(trace)
        try:
            with files.atomic(tmp_path / "x.txt") as tmp:
                sys.settrace(None)
                tmp.write_text("x")
            return True
        except Signal:
            return False
        finally:
            sys.settrace(None)
            files.remove_live_temporaries()         # what shadelab.cli.main does on the way out

    k = 1
    while not run_until(k):
        assert sorted(q.name for q in tmp_path.iterdir()) == [], f"a signal at bytecode {k} of atomic()"
        k += 1
    assert k > 50                                     # every bytecode up to the block was tried
    assert [q.name for q in tmp_path.iterdir()] == ["x.txt"] and files._live == set()


# ------------------------------------------------------------------ scene files

@pytest.mark.process
def test_a_fifo_as_the_scene_file_is_refused_at_once(tmp_path):
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    t0 = time.monotonic()
    r = run_cli("render", fifo, "-o", tmp_path / "o.png")
    assert r.returncode == 2 and "FIFO" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert time.monotonic() - t0 < 30


@pytest.mark.parametrize("kind", ["directory", "device", "too large", "not utf-8", "missing"])
def test_scene_files_must_be_regular_small_utf8(tmp_path, capsys, kind):
    from shadelab.cli import main as cli
    from shadelab.scene import MAX_SCENE_BYTES

    p = tmp_path / "s.toml"
    if kind == "directory":
        p.mkdir()
    elif kind == "device":
        p.symlink_to("/dev/zero")
    elif kind == "too large":
        p.write_text("# " + "x" * MAX_SCENE_BYTES + "\n")
    elif kind == "not utf-8":
        p.write_bytes(b"name = '\xff'\n")
    assert cli.main(["render", str(p), "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("shadelab: error: ") and str(p) in err, err
    assert not (tmp_path / "o.png").exists()


def test_a_scene_file_at_the_size_limit_is_read(tmp_path):
    from shadelab.scene import MAX_SCENE_BYTES, load_scene

    head = "[output]\nsize = [32, 32]\n"
    p = tmp_path / "s.toml"
    p.write_text(head + "#" * (MAX_SCENE_BYTES - len(head) - 1) + "\n")
    assert p.stat().st_size == MAX_SCENE_BYTES
    assert load_scene(str(p)).width == 32


# ------------------------------------------------------------------ concurrency

@pytest.mark.process
def test_eight_runs_to_one_path_leave_one_whole_png(tmp_path):
    out = tmp_path / "same.png"
    procs = [popen("render", "sphere", "--size", "96x96", "--angle", "30", "-o", out) for _ in range(8)]
    results = [p.communicate(timeout=300) + (p.returncode,) for p in procs]
    assert [rc for _, _, rc in results] == [0] * 8, results
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same.png"]
    assert np.array_equal(read_png(out), render("sphere", width=96, height=96, angle=30.0)[..., :3])


@pytest.mark.process
def test_eight_runs_of_different_scenes_give_their_own_bytes(tmp_path):
    requests = [("sphere", "--angle", str(10 * k)) for k in range(3)] + \
               [("shadow", "--angle", str(10 * k)) for k in range(3)] + \
               [("specular", "--shading", "phong"), ("sample:cube", "--angle", "20")]
    procs = [popen("render", *req, "--size", "80x64", "-o", tmp_path / f"{k}.png") for k, req in enumerate(requests)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    for k, req in enumerate(requests):       # each against the same request rendered alone
        alone = tmp_path / f"alone{k}.png"
        assert run_cli("render", *req, "--size", "80x64", "-o", alone).returncode == 0
        assert (tmp_path / f"{k}.png").read_bytes() == alone.read_bytes(), req
    assert not temporaries(tmp_path)


def test_signal_handlers_are_restored_after_main():
    from shadelab.cli import main as cli
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    assert cli.main(["scenes"]) == 0
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before
