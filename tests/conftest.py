"""Fixtures and hooks for the whole suite; the helpers tests import are in helpers.py."""

from __future__ import annotations

import inspect
import os
import re
import sys
from pathlib import Path

import pytest
from hypothesis import settings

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


def _image_mode_here() -> dict:
    """{"mode", "why"} if test_images ran in this process and chose, else {}."""
    return getattr(sys.modules.get("test_images"), "IMAGE_MODE", None) or {}


def pytest_sessionfinish(session):
    """A pytest-xdist worker hands its image mode to the controller, which prints it."""
    out = getattr(session.config, "workeroutput", None)
    if out is not None and _image_mode_here():
        out["image_mode"] = dict(_image_mode_here())


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    _WORKERS_IMAGE_MODE.update(getattr(node, "workeroutput", {}).get("image_mode") or {})


def pytest_terminal_summary(terminalreporter):
    """Which thresholds the image tests judged with (exact or portable), and why."""
    chosen = _image_mode_here() or _WORKERS_IMAGE_MODE
    if chosen:
        terminalreporter.write_line(f"image tests: {chosen['mode']} mode ({chosen['why']})")


# ------------------------------------------------------------------ the layers (pyproject.toml registers them)
# process: the test starts a process (shadelab, a compiler, a nested pytest); browser: headless
# Chromium. Both are found here, once, from what the test and its fixtures call (through the
# module's own helpers), and both imply slow, as image does. slow: a second or more of work in
# this process, by name below (measured with --durations=0). `scripts/test -m "not slow"` is the
# inner loop.
PROCESS_CALLS = re.compile(r"\brun_cli\(|\bsubprocess\.|\bPopen\(|\bliteral\.build\(|render_fresh_process\(|"
                           r"render_with_driver\(|\bmeasure\(")
BROWSER_CALLS = re.compile(r"\bBrowser\(|\bbrowser\.run\(|\bchromium\(")
SLOW = {   # module: tests of a second or more in this process (on this 2-core machine)
    "test_analytic.py": {"test_shadow_is_where_the_chapters_shadow_pass_puts_it",
                         "test_the_truth_follows_every_scene_setting",
                         "test_phong_on_a_256x256_sphere_agrees_with_the_truth",
                         "test_truth_matches_dense_phong_for_any_light_and_angle",
                         "test_gouraud_on_the_floor_is_what_the_truth_exposes"},
    "test_atlas.py": {"*"},                  # the module's fixture runs the whole atlas
    "test_bench.py": {"test_sensitivity_bisection_finds_the_smallest_caught_on_the_ladder",
                      "test_sensitivity_portable_mode_catches_the_required_changes",
                      "test_the_mesh_speed_rows_time_every_stage_of_a_small_mesh"},
    "test_docs.py": {"test_an_atlas_run_goes_into_the_site"},
    "test_fuzz.py": {"test_every_command_line_ends_in_a_picture_or_one_error_line",
                     "test_the_fuzz_meets_every_kind_of_bad_input", "test_no_nan_reaches_a_pixel"},
    "test_numpy_backend.py": {"test_generated_scenes_agree_with_gl_and_never_give_nan", "test_every_toggle_agrees"},
    "test_pyrender.py": {"test_coverage_agrees_with_the_truth_on_a_dense_sphere"},
    "test_rasterizer.py": {"test_spans_hold_exactly_the_centres_whose_edge_tests_pass",
                           "test_one_pixel_lines_with_ends_on_the_half_pixel_grid"},
    "test_state.py": {"test_order_does_not_matter"},
    "test_teach_exercises.py": {"test_check_of_the_stub_exits_1_and_says_it_is_the_stub",
                                "test_no_stub_note_once_the_body_is_written_though_the_todo_comment_stays",
                                "test_check_renders_against_the_references_and_writes_the_report"},
    "test_tessellation.py": {"test_auto_keeps_the_mean_outline_error_within_a_third_of_a_pixel",
                             "test_auto_keeps_the_outline_within_a_third_of_a_pixel_on_the_other_scenes",
                             "test_a_smaller_highlight_needs_more_vertices_under_gouraud"},
    "test_witness_suite.py": {"test_gouraud_equals_fixed_function"},
}


def _source(obj) -> str:
    try:
        return inspect.getsource(obj)
    except (OSError, TypeError):
        return ""


def _helpers(module, pattern) -> re.Pattern | None:
    """The module's own functions that match pattern or call one that does, as a pattern of calls."""
    funcs = {n: _source(f) for n, f in vars(module).items()
             if inspect.isfunction(f) and f.__module__ == module.__name__ and not n.startswith("test_")}
    names: set[str] = set()
    while True:
        calls = re.compile(r"\b(?:" + "|".join(map(re.escape, sorted(names))) + r")\(") if names else None
        more = {n for n, text in funcs.items() if pattern.search(text) or (calls and calls.search(text))}
        if more <= names:
            return calls
        names |= more


def _layers(item, cache: dict) -> set[str]:
    module = item.module
    if module not in cache:
        cache[module] = {k: _helpers(module, p) for k, p in (("process", PROCESS_CALLS), ("browser", BROWSER_CALLS))}
    fixtures = item._fixtureinfo.name2fixturedefs
    text = _source(item.function) + "".join(_source(d.func) for n in item.fixturenames for d in fixtures.get(n, ()))
    found = set()
    for layer, pattern in (("process", PROCESS_CALLS), ("browser", BROWSER_CALLS)):
        if pattern.search(text) or (cache[module][layer] and cache[module][layer].search(text)) \
                or (layer == "browser" and {"browser", "chromium"} & set(item.fixturenames)):
            found.add(layer)
    name, slow = item.originalname or item.name, SLOW.get(Path(item.fspath).name, set())
    if found or item.get_closest_marker("image") or name in slow or "*" in slow:
        found.add("slow")
    return found


def pytest_collection_modifyitems(config, items):
    cache: dict = {}
    for item in items:
        for layer in sorted(_layers(item, cache)):
            item.add_marker(layer)
