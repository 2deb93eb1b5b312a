"""A student's GLSL runs under limits (shadelab.teach.sandbox): a loop, a compile that runs long, a
driver crash and a memory hog each end in a FAIL that says which, within the limit, with no process
left; a file that is no GLSL text, or asks for its own #version or #extension, is refused before
anything runs. Each case goes through the real command line."""

from __future__ import annotations

import json
import os
import re
import stat
import subprocess
import time
import uuid
from pathlib import Path

import pytest

from shadelab import shaders
from shadelab.cli.main import main
from shadelab.errors import UsageError
from shadelab.output.files import is_temporary_name
from shadelab.teach import catalogue, check, sandbox, stubs, student_file

from helpers import run_cli

CHUNKS = Path(shaders.glsl_dir()) / "chunks"
LIMIT_S = 2.0
MARGIN_S = 4.0      # the command's own start, the worker's, the kill and the report page
# the loop of the issue; llvmpipe ends a loop after 65535 iterations (Mesa's gallivm/lp_bld_limits.h
# LP_MAX_TGSI_LOOP_ITERATIONS), so the samples pass, and the per-fragment render runs for minutes
LOOP = """float lambert(vec3 N, vec3 L) {
    float x = dot(N, L);
    for (int i = 0; i < 2000000000; i++) x = sin(x * 1.0001 + 0.1);
    if (x > 2.0) return -1.0;       // never (|sin| <= 1), but the compiler cannot know: x is used
    return max(dot(N, L), 0.0);
}
"""
# a sum of 50000 terms: Mesa's GLSL compiler recurses once per term and overflows the stack
CRASH = "float lambert(vec3 N, vec3 L) {\n    float x = N.x;\n    return " + " + ".join(["x"] * 50000) + ";\n}\n"
# 2^14 inlined calls: Mesa inlines every function, so the compile doubles with each level
SLOW = "float g0(float x) { return sin(x); }\n" + "".join(
    f"float g{i}(float x) {{ return g{i - 1}(x) * g{i - 1}(x + 1.0); }}\n" for i in range(1, 15)) + \
    "float lambert(vec3 N, vec3 L) { return max(dot(N, L), 0.0) + 0.0 * g14(N.x); }\n"
# an array of 200 MB written in a loop: llvmpipe's draw grows its memory by gigabytes
MEMORY = """float lambert(vec3 N, vec3 L) {
    float a[50000000];
    for (int i = 0; i < 50000000; i++) a[i] = N.x * float(i);
    return a[int(L.z * 7.0)];
}
"""
# llvmpipe's threads each reserve address space: two of them give every machine the same start
TWO_THREADS = {"LP_NUM_THREADS": "2"}

STOPPED = [   # (id, text, flags, the FAIL line, JSON limit fields, the steps' verdicts)
    # the loop passes compile and samples (llvmpipe's loop limit) and runs away in the renders
    ("loop", LOOP, ["--time-limit", LIMIT_S], f"time limit: the check ran past {LIMIT_S:g} s",
     {"kind": "time", "seconds": LIMIT_S, "step": "renders"},
     [("compile", True), ("samples", True), ("renders", False)]),
    ("slow compile", SLOW, ["--time-limit", LIMIT_S], f"time limit: the check ran past {LIMIT_S:g} s",
     {"kind": "time", "seconds": LIMIT_S, "step": "compile"}, [("compile", False)]),
    ("crash", CRASH, ["--time-limit", 30], "crash: the driver died with SIGSEGV",
     {"kind": "crash", "signal": "SIGSEGV", "step": "compile"}, [("compile", False)]),
    ("memory", MEMORY, ["--time-limit", 30, "--memory-limit", 1600],
     "memory limit: the check needed more than 1600 MB of address space", {"kind": "memory", "megabytes": 1600},
     None),
]


def student(tmp_path: Path, text: str) -> Path:
    d = tmp_path / "ex"
    d.mkdir(parents=True, exist_ok=True)
    (d / "lambert.glsl").write_text(text)
    return d


def survivors(tag: str, wait_s: float = 2.0) -> list[str]:
    """Live processes whose environment holds tag (the command, its worker, their glslangValidator),
    as `ps` lists them, after up to wait_s for them to go."""
    deadline = time.monotonic() + wait_s
    while True:
        pids = []
        for d in Path("/proc").iterdir():
            try:
                if d.name.isdigit() and tag.encode() in (d / "environ").read_bytes():
                    pids.append(d.name)
            except OSError:
                continue
        if not pids or time.monotonic() > deadline:
            break
        time.sleep(0.05)
    if not pids:
        return []
    ps = subprocess.run(["ps", "-o", "pid,ppid,pgid,stat,cmd", "-p", ",".join(pids)], capture_output=True, text=True)
    return ps.stdout.splitlines()[1:]


def checked(tmp_path: Path, *args, env: dict | None = None) -> tuple[subprocess.CompletedProcess, float, list]:
    """`shadelab exercise check lambert DIR ARGS` with its temporary files under tmp_path:
    (the run, its seconds, the processes it left)."""
    tag = f"SHADELAB_TEST_TAG={uuid.uuid4().hex}"
    (tmp_path / "tmp").mkdir(exist_ok=True)
    t0 = time.monotonic()
    r = run_cli("exercise", "check", "lambert", *args,
                env={**(env or {}), "TMPDIR": str(tmp_path / "tmp"), tag.split("=")[0]: tag.split("=")[1]})
    return r, time.monotonic() - t0, survivors(tag)


@pytest.mark.process
@pytest.mark.parametrize("case,text,flags,line,limit,steps", STOPPED, ids=[s[0] for s in STOPPED])
def test_a_shader_that_runs_away_ends_in_a_fail_that_says_which_limit(tmp_path, case, text, flags, line, limit, steps):
    d = student(tmp_path, text)
    r, seconds, left = checked(tmp_path, d, *flags, env=TWO_THREADS)
    bound = float(flags[flags.index("--time-limit") + 1]) + MARGIN_S
    assert r.returncode == 1, (r.stdout, r.stderr)
    out = r.stdout.splitlines()
    assert f"  {line}" in out and out[-1] == "FAIL", r.stdout
    assert "Traceback" not in r.stderr and seconds < bound, (seconds, r.stderr)
    assert left == [], left
    assert list((tmp_path / "tmp").iterdir()) == []           # the worker's folder and glslang's are gone
    page = (d / "lambert-report" / "report.html").read_text()
    assert line in page                                        # the student's page says it too
    assert [f for f in (d / "lambert-report").rglob(".*") if is_temporary_name(f.name)] == []

    r, seconds, left = checked(tmp_path, d, *flags, "--json", env=TWO_THREADS)
    obj = json.loads(r.stdout)
    assert r.returncode == 1 and obj["passed"] is False and seconds < bound and left == []
    assert {k: obj["limit"][k] for k in limit} == limit and obj["limit"]["line"] == line, obj["limit"]
    assert obj["steps"][-1] == {"name": obj["limit"]["step"], "passed": False, "lines": [line]}
    if steps is not None:                # the steps done before the limit keep their verdicts
        assert [(s["name"], s["passed"]) for s in obj["steps"]] == steps
        assert ("samples", True) not in steps or obj["samples"]["passed"] is True


@pytest.mark.process
def test_deep_parentheses_end_in_a_compile_fail_at_once(tmp_path):
    """20000 nested parentheses: Mesa's parser stops at its stack depth (bison's YYMAXDEPTH, 10000)
    with "memory exhausted", a compile error like any other."""
    text = "float lambert(vec3 N, vec3 L) {\n    return " + "(" * 20000 + "max(dot(N, L), 0.0)" + ")" * 20000 + ";\n}\n"
    r, seconds, left = checked(tmp_path, student(tmp_path, text), "--time-limit", 20)
    assert r.returncode == 1 and "compile: FAIL" in r.stdout and "memory exhausted" in r.stdout, r.stdout
    assert seconds < 20 and left == []


def refusal(r: subprocess.CompletedProcess) -> str:
    assert r.returncode == 2 and r.stdout == "", (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("shadelab: error: "), r.stderr
    return lines[0]


REFUSED = [   # (id, what to put at DIR/lambert.glsl, words of the error)
    ("10 MB", lambda p: p.write_bytes(b"// " + b"x" * (10 << 20) + b"\n"), "at most 1048576"),
    ("not UTF-8", lambda p: p.write_bytes(b"// caf\xe9\nfloat lambert(vec3 N, vec3 L) { return 0.0; }\n"),
     "lambert.glsl:1: not UTF-8 text (byte 0xe9 at offset 6)"),
    ("NUL", lambda p: p.write_bytes(b"float lambert(vec3 N, vec3 L) {\n return 0.0; }\0\n"), "lambert.glsl:2: a NUL"),
    ("#version", lambda p: p.write_text("#version 330 core\n" + (CHUNKS / "lambert.glsl").read_text()),
     "lambert.glsl:1: a #version line"),
    ("#extension", lambda p: p.write_text("// mine\n  #  extension GL_ARB_gpu_shader5 : enable\n"
                                          + (CHUNKS / "lambert.glsl").read_text()),
     "lambert.glsl:2: a #extension line"),
    ("#line", lambda p: p.write_text("// mine\n#line 100\n" + (CHUNKS / "lambert.glsl").read_text()),
     "lambert.glsl:2: a #line line: #line renumbers the lines the compilers name"),
    ("directory", lambda p: p.mkdir(), "lambert.glsl is a directory"),
    ("FIFO", lambda p: os.mkfifo(p), "lambert.glsl is a FIFO"),
]


@pytest.mark.process
@pytest.mark.parametrize("case,make,words", REFUSED, ids=[c[0] for c in REFUSED])
def test_a_file_that_is_no_glsl_text_is_refused_before_anything_runs(tmp_path, case, make, words):
    d = tmp_path / "ex"
    d.mkdir()
    make(d / "lambert.glsl")
    r, seconds, left = checked(tmp_path, d)
    assert words in refusal(r) and seconds < 10 and left == []
    assert not (d / "lambert-report").exists()                # nothing ran, nothing written
    if case == "FIFO":
        assert stat.S_ISFIFO(os.stat(d / "lambert.glsl").st_mode)   # opened without blocking, left as it was


@pytest.mark.parametrize("text,found", [
    ("#version 300 es\n", (1, "version")),
    ("float a;\n/* a comment */ # version 330\n", (2, "version")),
    ("// x\n#ver\\\nsion 330\n", (2, "version")),                     # spliced at the backslash-newline
    ("/\\\n* hidden? */ #extension GL_foo : enable\n", (2, "extension")),  # the splice makes a comment first
    ("x = 1.0; // #version 330\n", None),                              # in a comment
    ("/* #extension GL_foo : enable\n */\n", None),
    ("float a;\n  # line 7 2\n", (2, "line")),                      # it would shift the errors' lines
    ("#define line 3\n", None),
    ("#define V 1\n#pragma optimize(off)\n#if V\n#endif\n", None),     # the preprocessor's other directives
])
def test_a_directive_is_found_as_the_preprocessor_finds_it(text, found):
    assert student_file.directive(text) == found


def test_the_real_chunks_and_the_stubs_carry_no_refused_directive():
    for name, ex in catalogue.EXERCISES.items():
        chunk = (CHUNKS / f"{'gouraud_shading' if name == 'phong_shading' else name}.glsl").read_text()
        assert student_file.directive(chunk) is None and student_file.directive(stubs.stub(ex)) is None, name


@pytest.mark.parametrize("flag,value", [("--time-limit", "0"), ("--time-limit", "nan"), ("--time-limit", "-1"),
                                        ("--memory-limit", "12"), ("--memory-limit", "1.5e3")])
def test_a_bad_limit_is_one_error_line(tmp_path, capsys, flag, value):
    assert main(["exercise", "check", "lambert", str(tmp_path), flag, value]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"shadelab: error: argument {flag}: {flag} wants"), err


@pytest.mark.process        # a sandbox worker: a process of its own
@pytest.mark.slow
@pytest.mark.parametrize("megabytes", [256, 700])
def test_a_memory_limit_below_what_the_driver_needs_is_refused(tmp_path, capsys, megabytes):
    """The worker reserves its address space before any student code runs: a limit that the driver
    passes on its own (256), or that leaves the check under sandbox.HEADROOM_MB above it (700), is
    the command's error (exit 2), not the student's FAIL."""
    d = student(tmp_path, (CHUNKS / "lambert.glsl").read_text())
    assert main(["exercise", "check", "lambert", str(d), "--memory-limit", str(megabytes)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and re.match(rf"shadelab: error: (the check's worker did not start within a memory limit "
                                      rf"of {megabytes} MB \(it reached \d+ MB\)|a memory limit of {megabytes} MB "
                                      rf"leaves the check less than 512 MB): ", err[0]), err
    assert not (d / "lambert-report").exists()


@pytest.mark.process        # a sandbox worker: a process of its own
@pytest.mark.slow
def test_a_worker_keeps_its_context_across_checks_and_is_replaced_after_a_limit(tmp_path):
    """What the class grader builds on: one child for many checks, a new one after a check it had to kill."""
    good, loop = student(tmp_path / "a", (CHUNKS / "lambert.glsl").read_text()), student(tmp_path / "b", LOOP)
    with sandbox.Worker(setup=check.OPEN_CONTEXT, setup_kwargs={"platform": "egl"}) as w:
        first = check.check_result("lambert", good, worker=w)
        pid = w.pid
        second = check.check_result("lambert", good, worker=w)
        assert first["passed"] and second["passed"] and w.pid == pid
        stopped = check.check_result("lambert", loop, time_limit=1.5, worker=w)
        assert stopped["limit"]["kind"] == "time" and not w.alive
        try:
            os.kill(pid, 0)
            gone = False
        except ProcessLookupError:
            gone = True
        assert gone
        again = check.check_result("lambert", good, worker=w)
        assert again["passed"] and w.pid not in (None, pid)


@pytest.mark.process        # a sandbox worker: a process of its own
@pytest.mark.slow
def test_a_job_that_raises_a_usage_error_is_one_error_and_the_worker_stays(tmp_path):
    """A chunk that includes another is the loader's refusal (shaders.ShaderError), raised in the child."""
    d = student(tmp_path, '#include "chunks/ambient.glsl"\n' + (CHUNKS / "lambert.glsl").read_text())
    with sandbox.Worker(setup=check.OPEN_CONTEXT) as w:
        with pytest.raises(UsageError, match=r"lambert.glsl:1: a chunk includes nothing"):
            check.check_result("lambert", d, worker=w)
        assert w.alive


def test_the_outcome_of_a_limit_is_data():
    o = sandbox.Outcome("crash", signal="SIGSEGV", step="compile", time_limit=10.0, memory_limit=4096)
    assert o.limit == {"kind": "crash", "seconds": None, "megabytes": None, "signal": "SIGSEGV", "step": "compile",
                       "line": "crash: the driver died with SIGSEGV"}
    assert sandbox.Outcome("ok").limit is None and sandbox.Outcome("ok").line == ""
    assert re.fullmatch(r"time limit: the check ran past 2\.5 s", sandbox.Outcome("time", time_limit=2.5).line)
