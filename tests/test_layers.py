"""The layers' check (tests/conftest.py): a test whose marks do not say what it does fails.

One nested pytest over a small module, with this suite's conftest.py and markers: each of its
tests does one thing (starts a process, starts one through a fixture, looks a library or the CPU
up, spins the CPU) with or without the mark that says so, and passes or fails as the check decides.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.process

HERE = Path(__file__).resolve().parent

CASES = '''
import ctypes.util
import platform
import subprocess
import sys
import time

import pytest


def spin(seconds):
    t0 = time.process_time()
    while time.process_time() - t0 < seconds:
        pass


@pytest.fixture(scope="module")
def started():
    return subprocess.run([sys.executable, "-c", "pass"]).returncode


def test_nothing():
    assert 1 + 1 == 2


def test_a_process_unmarked():
    subprocess.run([sys.executable, "-c", "pass"], check=True)


@pytest.mark.process
def test_a_process_marked():
    subprocess.run([sys.executable, "-c", "pass"], check=True)


def test_a_process_in_a_module_fixture_unmarked(started):
    assert started == 0


def test_a_process_in_a_module_fixture_unmarked_again(started):
    assert started == 0


def test_a_library_lookup():
    started = []
    sys.addaudithook(lambda event, args: started.append(args[0]) if event == "subprocess.Popen" else None)
    ctypes.util.find_library("m")
    assert started      # ldconfig or gcc


def test_a_platform_query():
    started = []
    sys.addaudithook(lambda event, args: started.append(args[0]) if event == "subprocess.Popen" else None)
    platform.processor()
    assert started      # uname -p


def test_a_second_of_cpu_unmarked():
    spin(1.05)


@pytest.mark.slow
def test_a_second_of_cpu_marked():
    spin(1.05)


@pytest.mark.process
def test_process_implies_slow(request):
    assert request.node.get_closest_marker("slow")


def test_a_process_unmarked_that_fails_anyway():
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    assert False, "its own failure"
'''

INI = """[pytest]
markers =
    image: image comparisons against reference_images/
    slow: seconds of work, a process or Chromium
    process: starts a process of its own
    browser: drives headless Chromium
"""


def test_a_test_that_does_more_than_its_marks_say_fails(tmp_path):
    (tmp_path / "conftest.py").write_text((HERE / "conftest.py").read_text())
    (tmp_path / "pytest.ini").write_text(INI)
    (tmp_path / "test_cases.py").write_text(CASES)
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rA", "-p", "no:randomly", "-p", "no:cacheprovider",
                        "-p", "no:xdist", "test_cases.py"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    outcome = {name: verdict for verdict, name in re.findall(r"^(PASSED|FAILED) test_cases.py::(\w+)", r.stdout, re.M)}
    assert outcome == {
        "test_nothing": "PASSED",
        "test_a_process_unmarked": "FAILED",
        "test_a_process_marked": "PASSED",
        "test_a_process_in_a_module_fixture_unmarked": "FAILED",
        "test_a_process_in_a_module_fixture_unmarked_again": "FAILED",
        "test_a_library_lookup": "PASSED",
        "test_a_platform_query": "PASSED",
        "test_a_second_of_cpu_unmarked": "FAILED",
        "test_a_second_of_cpu_marked": "PASSED",
        "test_process_implies_slow": "PASSED",
        "test_a_process_unmarked_that_fails_anyway": "FAILED",
    }, r.stdout[-3000:] + r.stderr[-2000:]
    said = r.stdout
    assert re.search(r"test_a_process_unmarked: its marks do not say what it does: it started python[\d.]*, "
                     r"and it is not marked process", said), said[-3000:]
    assert re.search(r"test_a_process_in_a_module_fixture_unmarked_again: .*it started python[\d.]*, and it is "
                     r"not marked process", said), said[-3000:]
    assert re.search(r"test_a_second_of_cpu_unmarked: .*it took 1\.\d s of CPU time, and it is not marked slow",
                     said), said[-3000:]
    # a test that failed on its own is reported for its own failure, not for its marks
    assert "its own failure" in said and "test_a_process_unmarked_that_fails_anyway: its marks" not in said
