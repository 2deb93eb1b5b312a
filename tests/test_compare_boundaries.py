"""The verdicts a person reads, held at their thresholds' boundaries: `shadelab compare`'s idiff
rule (--fail/--failpercent, --hardfail, --warn/--warnpercent, and the edge rule of --edges) and
`shadelab check`'s pass rule (--min-within1, --min-within2, --max-diff, --max-coverage-diff).

Each pair of images is generated with exactly N pixels over a threshold, N at and around the
allowed count (allowed - 1, allowed, allowed + 1), or with its largest difference at and just
over a hard limit. The values are dyadic floats (0.25, 0.5, 2^-k), so the difference OpenImageIO
computes is the one written here and "more than T" is tested at T itself and one float32 step
above it.
"""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest

from shadelab.cli.main import main
from shadelab.qa import compare as C

from helpers import run_cli

H, W = 100, 100            # 10 000 pixels: a percentage P allows P * 100 pixels
N = H * W
T = 0.25                   # --fail: a pixel fails when a channel differs by more than T
OVER = 0.5                 # a difference over T (and under 1)
ABOVE_T = float(np.nextafter(np.float32(T), np.float32(1)))   # the least float32 over T


def allowed_count(percent: float, npixels: int = N) -> int:
    """The most pixels "more than percent % of the image" allows, in exact arithmetic."""
    return int(Fraction(percent) / 100 * npixels)


def around(percents) -> list[tuple[float, int]]:
    """(percent, N) for N = allowed - 1, allowed, allowed + 1 (none below zero)."""
    return [(p, allowed_count(p) + d) for p in percents for d in (-1, 0, 1) if allowed_count(p) + d >= 0]


def pair_with(n: int, diff: float = OVER, base: float = 0.0, channel: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) float32 (H, W, 3): B is A with `n` pixels (spread over the image) changed by `diff`
    in one channel."""
    a = np.full((H, W, 3), base, np.float32)
    b = a.copy()
    idx = np.linspace(0, N - 1, n).astype(int) if n else np.array([], int)
    assert len(set(idx.tolist())) == n
    b.reshape(-1, 3)[idx, channel] += np.float32(diff)
    return a, b


def verdict(a: np.ndarray, b: np.ndarray, **th) -> C.Comparison:
    return C.compare_bufs(C.buf_from_array(a), C.buf_from_array(b), C.Thresholds(**th), flip=False)


# ------------------------------------------------------------------ --fail and --failpercent

# the percentages the tests use: the float rule (P / 100 * npixels) and the exact count agree on them
PERCENTS = (0.0, 0.01, 0.5, 1.0, 2.5, 10.0)


@pytest.mark.parametrize("percent, n", around(PERCENTS))
def test_failpercent_allows_exactly_its_count(percent, n):
    """N pixels over T pass while N <= P% of the image, and fail at one more."""
    allowed = allowed_count(percent)
    c = verdict(*pair_with(n), fail=T, failpercent=percent, warn=T, warnpercent=100.0)
    assert c.nfail == n
    assert c.passed is (n <= allowed), (n, allowed, c.reason)
    assert c.verdict == ("pass" if n <= allowed else "fail")
    if not c.passed:
        assert f"{n} pixels" in c.reason and f"allowed {percent:g}%" in c.reason


@pytest.mark.parametrize("diff, fails", [(T, False), (ABOVE_T, True), (OVER, True)])
def test_a_pixel_fails_only_over_fail(diff, fails):
    """--fail T: a difference of exactly T is not over it; the least float32 above T is."""
    c = verdict(*pair_with(5, diff), fail=T, failpercent=0.0, warn=1.0)
    assert c.nfail == (5 if fails else 0)
    assert c.passed is not fails


def test_failpercent_counts_pixels_not_channels():
    """A pixel with all three channels over T counts once."""
    a, b = pair_with(0)
    b[0, 0, :] += OVER
    b[0, 1, 0] += OVER
    c = verdict(a, b, fail=T, failpercent=allowed_count(0.02) / N * 100, warn=1.0)
    assert c.nfail == 2 and c.passed


# --------------------------------------------------------------------------- --hardfail

@pytest.mark.parametrize("hard", (0.5, 0.125, 2.0 ** -8))
@pytest.mark.parametrize("over", (False, True))
def test_hardfail_at_and_just_over_its_limit(hard, over):
    """One pixel whose difference is the hard limit passes; one float32 step more fails, however
    large the allowed share."""
    diff = float(np.nextafter(np.float32(hard), np.float32(2))) if over else hard
    a, b = pair_with(1, diff)
    c = verdict(a, b, fail=T, failpercent=100.0, hardfail=hard, warn=1.0)
    assert c.maxerror == pytest.approx(diff, abs=0)
    assert c.passed is not over, c.reason
    if over:
        assert "hard limit" in c.reason


def test_hardfail_none_is_no_limit():
    c = verdict(*pair_with(1, 0.75), fail=T, failpercent=100.0, hardfail=None, warn=1.0)
    assert c.passed and c.maxerror == 0.75


def test_failpercent_is_judged_before_hardfail():
    """Both broken: the reason is the count (idiff's order)."""
    c = verdict(*pair_with(3, 0.75), fail=T, failpercent=0.0, hardfail=0.5)
    assert not c.passed and "3 pixels" in c.reason


# ---------------------------------------------------------------- --warn and --warnpercent

@pytest.mark.parametrize("percent, n", around((0.0, 0.5, 2.5)))
def test_warnpercent_warns_only_over_its_count(percent, n):
    """N pixels over --warn (none over --fail): the pair passes, and warns only when N is more
    than warnpercent of the image."""
    allowed = allowed_count(percent)
    c = verdict(*pair_with(n, 0.125), fail=T, failpercent=0.0, warn=WARN, warnpercent=percent)
    assert c.passed and c.nfail == 0 and c.nwarn == n
    assert c.verdict == ("warn" if n > allowed else "pass"), (n, allowed)


WARN = 2.0 ** -4


@pytest.mark.parametrize("diff, warns", [(WARN, False), (float(np.nextafter(np.float32(WARN), np.float32(1))), True)])
def test_a_pixel_warns_only_over_warn(diff, warns):
    c = verdict(*pair_with(1, diff), fail=T, warn=WARN, warnpercent=0.0)
    assert c.passed and c.nwarn == int(warns) and c.verdict == ("warn" if warns else "pass")


# ------------------------------------------------------------------------- the edge rule

def step_pair(shifted_rows: int, lo: float = 0.0, hi: float = 1.0, col: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """A vertical edge (lo left of `col`, hi from it), and B with the edge one pixel to the right
    on `shifted_rows` rows: what two rasterizers placing one edge differently give."""
    a = np.full((H, W, 3), lo, np.float32)
    a[:, col:] = hi
    b = a.copy()
    rows = np.linspace(0, H - 1, shifted_rows).astype(int) if shifted_rows else np.array([], int)
    b[rows, col] = lo
    return a, b


@pytest.mark.parametrize("edge_percent, n", around((0.0, 0.05, 0.5)))
def test_edge_failpercent_bounds_the_pixels_that_differ_at_edges(edge_percent, n):
    """Pixels at an edge may differ (a one-pixel shift stays inside the other image's
    neighbourhood), but no more of them than --edge-failpercent allows."""
    allowed = allowed_count(edge_percent)
    c = verdict(*step_pair(n), fail=T, failpercent=0.0, warn=1.0, edges=1, edge_failpercent=edge_percent)
    e = c.edge_groups["edges"]
    assert e["ndiffer"] == n and e["nfail"] == 0 and c.edge_groups["off_edges"]["nfail"] == 0
    assert e["differ_percent"] == pytest.approx(100.0 * n / N) and e["allowed_percent"] == edge_percent
    assert c.passed is (n <= allowed), (n, allowed, c.reason)
    if not c.passed:
        assert "at edges" in c.reason


@pytest.mark.parametrize("diff, fails", [(T, False), (ABOVE_T, True)])
def test_edges_a_pixel_fails_only_over_fail(diff, fails):
    """With --edges as without: a lone pixel T off (T outside the other image's neighbourhood)
    does not fail, the least float32 over T does."""
    c = verdict(*pair_with(5, diff), fail=T, failpercent=0.0, warn=1.0, edges=1, edge_failpercent=100.0)
    assert c.edge_groups["edges"]["nfail"] == (5 if fails else 0) and c.passed is not fails


BELOW_3_4 = float(np.nextafter(np.float32(0.75), np.float32(0)))


@pytest.mark.parametrize("value, counted", [(0.75, False), (BELOW_3_4, True)])
def test_edges_a_pixel_differs_at_an_edge_only_over_fail(value, counted):
    """A pixel beside an edge from 0 to 1 that is 0.75 differs by T, not more: it is not counted
    against --edge-failpercent; the float32 below 0.75 is."""
    a, b = step_pair(0)
    b[:4, 50] = value
    c = verdict(a, b, fail=T, failpercent=0.0, warn=1.0, edges=1, edge_failpercent=0.0)
    assert c.edge_groups["edges"]["ndiffer"] == (4 if counted else 0) and c.passed is not counted


@pytest.mark.parametrize("delta", (-1, 0, 1))
def test_edges_a_colour_outside_the_neighbourhood_counts_against_failpercent(delta):
    """At an edge from 0 to 0.5, a pixel of 1.0 lies 0.5 outside the other image's neighbourhood:
    it fails by idiff's rule on that distance, counted against --failpercent."""
    allowed = allowed_count(0.05)
    n = allowed + delta
    a, b = step_pair(0, 0.0, 0.5)
    rows = np.linspace(0, H - 1, n).astype(int)
    b[rows, 50] = 1.0
    c = verdict(a, b, fail=T, failpercent=0.05, warn=1.0, edges=1, edge_failpercent=100.0)
    assert c.edge_groups["edges"]["nfail"] == n
    assert c.passed is (n <= allowed), (n, allowed, c.reason)


@pytest.mark.parametrize("over", (False, True))
def test_edges_hardfail_on_the_judged_error(over):
    """With --edges the hard limit applies to the distance outside the neighbourhood."""
    a, b = step_pair(0, 0.0, 0.5)
    value = np.nextafter(np.float32(0.75), np.float32(1)) if over else np.float32(0.75)
    b[10, 50] = value
    outside = float(value - np.float32(0.5))     # exact (Sterbenz)
    c = verdict(a, b, fail=0.125, failpercent=100.0, hardfail=0.25, warn=1.0, edges=1, edge_failpercent=100.0)
    assert c.edge_groups["edges"]["outside_maxerror"] == pytest.approx(outside, abs=0)
    assert c.passed is not over, c.reason


@pytest.mark.parametrize("step, is_edge", [(0.25, False), (ABOVE_T, True)])
def test_edge_contrast_an_edge_is_a_range_over_it(step, is_edge):
    """A step of exactly --edge-contrast is no edge (its shifted pixels are judged plainly and
    fail); a step just over it is one (they are excused)."""
    a, b = step_pair(3, 0.0, step)
    c = verdict(a, b, fail=0.125, failpercent=0.0, warn=1.0, edges=1, edge_contrast=0.25, edge_failpercent=100.0)
    assert (c.edge_groups["edges"]["npixels"] > 0) is is_edge
    assert c.passed is is_edge, c.reason


# ----------------------------------------------------------------------------- the CLI

def write_png(path, pixels: np.ndarray) -> str:
    assert C.buf_from_array(pixels).write(str(path))
    return str(path)


@pytest.fixture(scope="module")
def pngs(tmp_path_factory):
    """8-bit files: B has N pixels 3/255 over A (--fail 2.5/255), N around 1% of 10 000 pixels,
    and one with a single pixel 10/255 over (for --hardfail 9.5/255)."""
    d = tmp_path_factory.mktemp("boundaries")
    a = np.full((H, W, 3), 100, np.uint8)
    files = {"a": write_png(d / "a.png", a)}
    allowed = allowed_count(1.0)
    for n in (allowed, allowed + 1):
        b = a.copy()
        b.reshape(-1, 3)[np.linspace(0, N - 1, n).astype(int), 0] += 3
        files[n] = write_png(d / f"b{n}.png", b)
    b = a.copy()
    b[7, 9, 2] += 10
    files["hard"] = write_png(d / "hard.png", b)
    return files


@pytest.mark.process
@pytest.mark.parametrize("delta", (0, 1))
def test_cli_failpercent_exit_status_and_json(pngs, delta):
    n = allowed_count(1.0) + delta
    r = run_cli("compare", pngs["a"], pngs[n], "--fail", str(2.5 / 255), "--failpercent", "1",
                "--warn", "1", "--json")
    j = json.loads(r.stdout)
    assert j["nfail"] == n
    assert (r.returncode, j["passed"], j["verdict"]) == ((0, True, "pass") if delta == 0 else (1, False, "fail"))


@pytest.mark.process
@pytest.mark.parametrize("hard, status", [(10.5, 0), (9.5, 1)])
def test_cli_hardfail_exit_status(pngs, hard, status):
    r = run_cli("compare", pngs["a"], pngs["hard"], "--fail", str(2.5 / 255), "--failpercent", "1",
                "--hardfail", str(hard / 255), "--json")
    j = json.loads(r.stdout)
    assert r.returncode == status and j["passed"] is (status == 0)
    assert j["worst_pixel"] == {"x": 9, "y": 7, "channel": 2, "error": j["maxerror"]}


# ------------------------------------------------------------------------ check's pass rule

CH, CW = 32, 64           # 2048 pixels: a share k / 2048 is exact in binary


@pytest.fixture
def check_renders(monkeypatch):
    """`shadelab check` in this process with the two backends' renders replaced by a generated
    pair: set ["b"] (and the coverage masks) before calling main."""
    from shadelab.qa import check as check_mod

    a = np.full((CH, CW, 3), 128, np.uint8)
    state = {"a": a, "b": a.copy(), "cover_a": np.ones((CH, CW), bool), "cover_b": np.ones((CH, CW), bool)}

    def fake(backend, platform, scene):
        return (state["a"], state["cover_a"]) if backend == "gl" else (state["b"], state["cover_b"])

    monkeypatch.setattr(check_mod, "render_with_coverage", fake)
    return state


def run_check(capsys, *flags) -> tuple[int, dict]:
    status = main(["check", "sphere", "--size", f"{CW}x{CH}", "--json", *flags])
    return status, json.loads(capsys.readouterr().out)


def with_steps(state, n: int, steps: int) -> None:
    b = state["a"].copy()
    b.reshape(-1, 3)[np.linspace(0, CH * CW - 1, n).astype(int), 1] += steps
    state["b"] = b


@pytest.mark.parametrize("k, status", [(15, 0), (16, 0), (17, 1)])
def test_check_min_within1_at_its_share(check_renders, capsys, k, status):
    """--min-within1 (2048 - 16) / 2048: 16 pixels beyond 1/255 pass, 17 fail."""
    with_steps(check_renders, k, 2)
    share = (CH * CW - 16) / (CH * CW)
    s, r = run_check(capsys, "--min-within1", repr(share), "--max-diff", "255")
    assert r["within1"] == (CH * CW - k) / (CH * CW)
    assert s == status and r["pass"] is (status == 0)


@pytest.mark.parametrize("k, status", [(7, 0), (8, 0), (9, 1)])
def test_check_min_within2_at_its_share(check_renders, capsys, k, status):
    """k pixels 3/255 off and 64 more 2/255 off (beyond 1/255, within 2/255): --min-within2
    (2048 - 8) / 2048 passes 8 and fails 9, whatever the share within 1/255."""
    with_steps(check_renders, k, 3)
    b = check_renders["b"].reshape(-1, 3)
    b[np.flatnonzero(b[:, 1] == check_renders["a"].reshape(-1, 3)[:, 1])[:64], 1] += 2
    share = (CH * CW - 8) / (CH * CW)
    s, r = run_check(capsys, "--min-within1", "0", "--min-within2", repr(share), "--max-diff", "255")
    assert r["within2"] == (CH * CW - k) / (CH * CW) and r["within1"] == (CH * CW - k - 64) / (CH * CW)
    assert s == status and r["pass"] is (status == 0)


def test_check_within_k_includes_k(check_renders, capsys):
    """A pixel exactly 1/255 off is within 1/255, one 2/255 off within 2/255."""
    with_steps(check_renders, 10, 1)
    s, r = run_check(capsys, "--min-within1", "1", "--max-diff", "1")
    assert r["within1"] == 1.0 and s == 0
    with_steps(check_renders, 10, 2)
    s, r = run_check(capsys, "--min-within1", "0", "--min-within2", "1", "--max-diff", "2")
    assert r["within2"] == 1.0 and r["within1"] == (CH * CW - 10) / (CH * CW) and s == 0


def test_check_against_fails_when_any_backend_fails(check_renders, capsys, monkeypatch, tmp_path):
    """--against with several backends: exit 1 when one fails, whichever comes last."""
    from shadelab.qa import check as check_mod

    target = check_renders["a"]
    off = target.copy()
    off[0, 0, 1] += 10
    monkeypatch.setattr(check_mod, "read_rgb8", lambda path: target)
    renders = {"gl": off, "legacy": target, "numpy": target}
    monkeypatch.setattr(check_mod, "against_image", lambda scene, b, platform, t, label: dict(
        check_mod.agreement(renders[b], t), backends=[b, label]))
    for order, status in (("gl,legacy", 1), ("legacy,gl", 1), ("legacy,numpy", 0)):
        s, r = run_check(capsys, "--backends", order, "--against", str(tmp_path / "x.png"))
        assert s == status and r["pass"] is (status == 0), order
        assert [x["pass"] for x in r["results"]] == [b != "gl" for b in order.split(",")]


@pytest.mark.parametrize("steps, status", [(2, 0), (3, 0), (4, 1)])
def test_check_max_diff_at_its_limit(check_renders, capsys, steps, status):
    with_steps(check_renders, 1, steps)
    s, r = run_check(capsys, "--min-within1", "0", "--max-diff", "3")
    assert r["max_diff"] == steps and s == status and r["pass"] is (status == 0)


@pytest.mark.parametrize("k, status", [(4, 0), (5, 0), (6, 1)])
def test_check_max_coverage_diff_at_its_limit(check_renders, capsys, k, status):
    cover = np.ones((CH, CW), bool)
    cover.reshape(-1)[:k] = False
    check_renders["cover_b"] = cover
    s, r = run_check(capsys, "--max-coverage-diff", "5")
    assert r["coverage_diff"] == k and s == status and r["pass"] is (status == 0)
