"""The mutation campaign: would the suite have caught a real bug in the code that makes pixels?

    scripts/mutation [--out DIR] [--only NAME,...] [--no-generated] [--list]
    python -m shadelab.bench.mutation ...

Each mutant of the catalogue (shadelab.bench.mutants: one classic mistake, written as exact
snippets and their replacements) is applied to a clean copy of the tree (git's tracked and
untracked, not ignored, files, copied once into a temporary directory; each mutant's files are
restored from the clean tree after it) and judged there, with this tree's .venv and
PYTHONPATH=COPY/src so that `shadelab` imports from the copy (checked: shadelab.__file__):

1. the reference images alone: every reference request rendered and compared with its
   reference in exact and in portable mode (shadelab.qa.manifest, the image tests' comparison,
   without FLIP), the set before the added references and after (BEFORE, all): a render
   byte-identical to the clean tree's passes as the clean one does, and each mode stops at its
   first failing reference, the BEFORE set first (so `failing` names the first, not all);
2. the suite as CI runs it (CI=true, pytest -x -q -p no:cacheprovider): where the references
   catch it, the first failing reference's image test alone (its pytest id is the killer);
   otherwise the mutant's likely killers first, then the rest of the suite, until one fails;
3. a mutant no test kills is checked for equivalence: byte-identical renders of every request
   the project knows (the references' requests on gl, numpy and legacy, and every render the
   atlas makes, `shadelab atlas --quick`), against the clean tree's.

DIR/mutation.json and DIR/index.html: per mutant its file and line (where the snippet sits
now), the mistake, killed by / survived / equivalent, its time, and per mode whether the
references alone catch it. A snippet that is not found exactly once stops the campaign with
the mutant's name (the catalogue must be re-anchored).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import html
import json
import os
import pickle
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from shadelab.bench.mutants import Mutant, catalogue

ROOT = Path(__file__).resolve().parent.parent.parent.parent
# the references the chapter's scenes had before the campaign added its own
BEFORE = tuple(f"{s}-{v}" for s in ("sphere", "shadow", "specular")
               for v in ("gouraud", "phong", "flat", "lighting-off", "angle-30", "light-moved")) \
    + ("specular-specular-off",)
MODES = ("exact", "portable")
CI_PYTEST = ["-x", "-q", "-p", "no:cacheprovider"]
# the rest of the suite, after a mutant's likely killers: quick and pixel-heavy files first
SUITE_ORDER = ("tests/test_lighting.py", "tests/test_shaders.py", "tests/test_geometry.py",
               "tests/test_shadow_matrix.py", "tests/test_glmath.py", "tests/test_state.py",
               "tests/test_rasterizer.py", "tests/test_numpy_backend.py", "tests/test_equivalence.py",
               "tests/test_witness_suite.py", "tests/test_shadow_fixes.py", "tests/test_analytic.py",
               "tests/test_scene.py", "tests/test_meshes.py", "tests/test_images.py")
SKIP_IN_SUITE = ("tests/test_mutation.py",)   # the campaign's own test runs mutants itself
PYTEST_TIMEOUT = 900


class MutantError(Exception):
    """A mutant whose snippet is not where the catalogue says."""


# ------------------------------------------------------------------------------ applying

def locate(root: Path, mutant: Mutant) -> list[dict]:
    """[{path, line}] of each edit's snippet in `root`, or MutantError naming the mutant."""
    out = []
    for path, original, _ in mutant.edits:
        f = root / path
        if not f.exists():
            raise MutantError(f"mutant {mutant.name}: {path} does not exist (re-anchor the catalogue)")
        text = f.read_text()
        count = text.count(original)
        if count != 1:
            raise MutantError(f"mutant {mutant.name}: its snippet {original.strip()[:60]!r} occurs {count} times in "
                              f"{path}, not once (re-anchor the catalogue)")
        out.append({"path": path, "line": text[:text.index(original)].count("\n") + 1 + (original[:1] == "\n")})
    return out


def apply(copy: Path, mutant: Mutant) -> None:
    for path, original, replacement in mutant.edits:
        f = copy / path
        f.write_text(f.read_text().replace(original, replacement, 1))


def restore(copy: Path, clean: Path, mutant: Mutant) -> None:
    for path, _, _ in mutant.edits:
        shutil.copy2(clean / path, copy / path)


def clean_copy(root: Path, dest: Path) -> Path:
    """The tree's tracked and untracked (not ignored) files, copied into dest, with the tree's
    .venv linked beside them: a test that runs the installed `.venv/bin/shadelab` (test_atlas's
    card commands) finds it there, and it imports shadelab from the copy's src (PYTHONPATH
    comes before the editable install's path)."""
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=root, check=True,
                            capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        src = root / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    if (root / ".venv").is_dir() and not (dest / ".venv").exists():
        (dest / ".venv").symlink_to(root / ".venv")
    return dest


# where the copy's references are, when not its own reference_images/ (tests/test_mutation.py: a subset)
REFERENCE_DIR: dict = {}


def copy_env(copy: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("SHADELAB_IMAGE_MODE", "SHADELAB_REFERENCE_DIR",
                                                              "SHADELAB_TEST_OUTPUT", "PYOPENGL_PLATFORM")}
    if REFERENCE_DIR.get("path"):
        env["SHADELAB_REFERENCE_DIR"] = str(REFERENCE_DIR["path"])
    env["SHADELAB_TEST_OUTPUT"] = str(copy / "test-output")
    env["PYTHONPATH"] = str(copy / "src")
    env["CI"] = "true"
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


# ------------------------------------------------------------------------------ the probe (in the copy)

def _digest(px) -> str:
    return hashlib.sha256(memoryview(px.tobytes())).hexdigest()[:16]


def probe(out: str, clean: str = "", known: str = "", before: str = ",".join(BEFORE), gl_only: str = "") -> None:
    """In the copy: every reference request rendered and judged in both modes, and (with
    `known`, a pickle of atlas scenes) the digests of every request the project knows.
    `clean`: the clean tree's probe (JSON), whose references all pass: a render byte-identical
    to the clean one passes in both modes without comparing again, and one that passes the exact
    thresholds passes the portable ones, which are the exact ones off edges and more lenient at
    them (checked per reference, else compared)."""
    import shadelab
    from shadelab.qa import manifest as MAN
    from shadelab.qa import references as REF

    result = {"module": shadelab.__file__, "references": {}, "digests": {}, "errors": {}}
    base = json.loads(Path(clean).read_text())["digests"] if clean else {}
    before = tuple(before.split(","))
    d = MAN.reference_dir()
    manifest = MAN.load_manifest(d)
    changed = {}
    for name, entry in sorted(manifest["images"].items()):
        e = entry["request"]
        req = {"name": name, "scene": e["scene"], "overrides": e["overrides"], "backend": e["backend"],
               "platform": e["platform"]}
        try:
            new = REF.render_request(req)
        except Exception as exc:          # a mutant may break the render itself: the test fails too
            result["references"][name] = {m: False for m in MODES}
            result["errors"][name] = f"{type(exc).__name__}: {exc}"[:300]
            continue
        key = f"gl:{name}"
        result["digests"][key] = _digest(new)
        if base and base.get(key) == result["digests"][key]:
            result["references"][name] = {m: True for m in MODES}
        else:
            changed[name] = (entry, new)
    # the verdicts the kill rates need, per mode: the "before" set first, then the added
    # references, each mode stopping at its first failing reference (None: not compared)
    order = sorted(changed, key=lambda n: (n not in before, n))
    for m in MODES:
        for name in order:
            entry, new = changed[name]
            v = result["references"].setdefault(name, {})
            if m == "portable" and v.get("exact") and _lenient(MAN.thresholds_of(entry, "exact"),
                                                              MAN.thresholds_of(entry, "portable")):
                v[m] = True
            else:
                v[m] = bool(MAN.compare_with_reference_entry(entry, new, d, flip=False, name=name,
                                                             mode=m)[0].passed)
            if not v[m] and base:          # the clean tree's probe compares every reference
                break
    for v in result["references"].values():
        for m in MODES:
            v.setdefault(m, None)
    if known:
        for name, entry in sorted(manifest["images"].items()):
            e = entry["request"]
            req = {"name": name, "scene": e["scene"], "overrides": e["overrides"], "backend": e["backend"],
                   "platform": e["platform"]}
            for backend in () if gl_only else ("numpy", "legacy"):
                _digest_into(result, f"{backend}:{name}", lambda b=backend, r=req: REF.render_request(r, backend=b))
        from shadelab.atlas.common import plain_gl, render
        for k, (s, backend, float_target, plain) in enumerate(pickle.loads(Path(known).read_bytes())):
            if gl_only and (backend != "gl" or plain):
                continue
            if backend == "legacy" and s.stacks > s.slices and not s.mesh_path:
                # real GLU reads sinCache2a[stacks] uninitialised there (quad.c; the atlas's
                # sphere-poles): the witness's bytes are not a function of the request
                continue
            _digest_into(result, f"atlas{k}:{backend}{':plain' if plain else ''}",
                         lambda s=s, b=backend, f=float_target, p=plain: plain_gl(s) if p else render(s, b, f))
    Path(out).write_text(json.dumps(result))


def _lenient(exact: dict, portable: dict) -> bool:
    """Are the portable thresholds no stricter than the exact ones, pixel for pixel?"""
    return all(portable.get(k, 0.0) >= exact.get(k, 0.0) for k in ("fail", "failpercent", "hardfail", "warnpercent"))


def _digest_into(result: dict, key: str, make) -> None:
    try:
        result["digests"][key] = _digest(make())
    except Exception as exc:
        result["digests"][key] = f"error {type(exc).__name__}"


def collect_atlas(out: str) -> None:
    """In the clean copy: run `shadelab atlas --quick` with its render calls recorded, and
    pickle the (scene, backend, float target, plain profile) of each."""
    import sys as _sys

    from shadelab import atlas
    from shadelab.atlas import common

    seen, calls = set(), []
    real_render, real_plain = common.render, common.plain_gl

    def render(s, backend="gl", float_target=False):
        key = (repr(s), backend, float_target, False)
        if key not in seen:
            seen.add(key)
            calls.append((s, backend, float_target, False))
        return real_render(s, backend, float_target)

    def plain_gl(s):
        key = (repr(s), "gl", False, True)
        if key not in seen:
            seen.add(key)
            calls.append((s, "gl", False, True))
        return real_plain(s)

    atlas._load_modes()
    for mod in list(_sys.modules.values()):
        if getattr(mod, "__name__", "").startswith("shadelab.atlas"):
            for attr, new in (("render", render), ("plain_gl", plain_gl)):
                if getattr(mod, attr, None) in (real_render, real_plain):
                    setattr(mod, attr, new)
    with tempfile.TemporaryDirectory() as tmp:
        atlas.run_atlas(list(atlas.MODES), True, Path(tmp), False)
    Path(out).write_bytes(pickle.dumps(calls))


# ------------------------------------------------------------------------------ the campaign

def run_python(copy: Path, args: list[str], timeout: int = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=copy, env=copy_env(copy), capture_output=True, text=True,
                          timeout=timeout)


def run_probe(copy: Path, tmp: Path, known: Path | None = None, clean: Path | None = None,
              before: tuple = BEFORE, gl_only: bool = False) -> dict:
    out = tmp / "probe.json"
    if out.exists():
        out.unlink()
    args = ["-c", "import sys; from shadelab.bench.mutation import probe; probe(*sys.argv[1:])", str(out),
            str(clean or ""), str(known or ""), ",".join(before), "1" if gl_only else ""]
    r = run_python(copy, args)
    if r.returncode != 0 or not out.exists():
        return {"crashed": (r.stderr.strip().splitlines() or ["no message"])[-1][:300]}
    result = json.loads(out.read_text())
    if not Path(result["module"]).resolve().is_relative_to(copy.resolve()):
        raise MutantError(f"the probe imported shadelab from {result['module']}, not the copy {copy}")
    return result


def run_pytest(copy: Path, targets: list[str], extra: list[str] | None = None) -> dict:
    """pytest as CI runs it, -x; {"passed": bool, "first_failure": id, "seconds"}."""
    t0 = time.time()
    r = subprocess.run([sys.executable, "-m", "pytest", *CI_PYTEST, *(extra or []), *targets], cwd=copy,
                       env=copy_env(copy), capture_output=True, text=True, timeout=PYTEST_TIMEOUT)
    first = None
    for line in r.stdout.splitlines():
        mm = re.match(r"(FAILED|ERROR) (\S+)", line)
        if mm:
            first = mm.group(2)
            break
    if r.returncode not in (0, 5) and first is None:
        first = f"pytest exit {r.returncode}: " + ((r.stdout + r.stderr).strip().splitlines() or [""])[-1][:200]
    return {"passed": r.returncode in (0, 5), "first_failure": first, "seconds": round(time.time() - t0, 1)}


def suite_files(copy: Path, first: tuple) -> list[str]:
    every = sorted(str(p.relative_to(copy)) for p in (copy / "tests").glob("test_*.py"))
    order = [*first, *SUITE_ORDER, *every]
    seen, out = set(), []
    for f in order:
        if f not in seen and f in every and f not in SKIP_IN_SUITE:
            seen.add(f)
            out.append(f)
    return out


def reference_verdicts(refs: dict, before: tuple = BEFORE) -> dict:
    """Per mode: does the reference set (before, after) catch it, and which references fail."""
    out = {}
    for mode in MODES:
        failing = sorted(n for n, v in refs.items() if v[mode] is False)
        out[mode] = {"before": any(n in before for n in failing), "after": bool(failing), "failing": failing}
    return out


def judge(mutant: Mutant, copy: Path, clean: Path, tmp: Path, base: dict, known: Path | None,
          full_suite: bool = True, before: tuple = BEFORE) -> dict:
    t0 = time.time()
    where = locate(clean, mutant)
    row = {"name": mutant.name, "mistake": mutant.mistake, "area": mutant.area, "generated": mutant.generated,
           "where": where, "edits": [{"path": p, "original": o, "replacement": r} for p, o, r in mutant.edits]}
    apply(copy, mutant)
    try:
        pr = run_probe(copy, tmp, clean=tmp / "clean-probe.json", before=before)
        if "crashed" in pr:
            row["references"] = {m: {"before": True, "after": True, "failing": ["(every render: " + pr["crashed"] +
                                                                                  ")"]} for m in MODES}
            first_ref = min(n for n in base["references"] if n in before)
        else:
            row["references"] = reference_verdicts(pr["references"], before)
            row["render_errors"] = pr["errors"]
            failing = row["references"]["exact"]["failing"]
            first_ref = next((n for n in failing if n in before), failing[0] if failing else None)
        row["pixels_changed_on_references"] = "crashed" in pr or any(
            pr["digests"].get(k) != v for k, v in base["digests"].items() if k.startswith("gl:"))
        if known and not row["references"]["exact"]["after"]:
            # the references miss it: does it change a picture the gl backend makes for a request
            # the project knows (the references' and the atlas's)?
            vis = run_probe(copy, tmp, known, clean=tmp / "clean-probe.json", before=before, gl_only=True)
            row["gl_requests_changed"] = None if "crashed" in vis else sorted(
                k for k, v in vis["digests"].items() if base["digests"].get(k) != v)
        status, killed_by, runs = "survived", None, []
        if first_ref:
            t = run_pytest(copy, [f"tests/test_images.py::test_image_matches_reference[{first_ref}]"])
            runs.append({"targets": f"test_image_matches_reference[{first_ref}]", **t})
            if not t["passed"]:
                status, killed_by = "killed", t["first_failure"]
        if status != "killed":
            files = suite_files(copy, mutant.tests)
            first = [f for f in files if f in mutant.tests] or files[:3]
            t = run_pytest(copy, first)
            runs.append({"targets": " ".join(first), **t})
            if not t["passed"]:
                status, killed_by = "killed", t["first_failure"]
            elif full_suite:
                rest = [f for f in files if f not in first and f != "tests/test_images.py"]
                eq = equivalence(copy, tmp, base, known)
                row["equivalence"] = eq
                if eq["identical"]:
                    status = "equivalent"
                else:
                    t = run_pytest(copy, rest)
                    runs.append({"targets": "the rest of the suite", **t})
                    if not t["passed"]:
                        status, killed_by = "killed", t["first_failure"]
        row.update(status=status, killed_by=killed_by, pytest=runs, seconds=round(time.time() - t0, 1))
        if status == "equivalent":
            row["equivalent_because"] = mutant.equivalent or "(no reason in the catalogue: look at it)"
        elif mutant.equivalent:
            row["expected_equivalent_but"] = mutant.equivalent
    finally:
        restore(copy, clean, mutant)
    return row


def equivalence(copy: Path, tmp: Path, base: dict, known: Path | None) -> dict:
    pr = run_probe(copy, tmp, known, clean=tmp / "clean-probe.json")
    if "crashed" in pr:
        return {"identical": False, "why": pr["crashed"]}
    differ = sorted(k for k, v in base["digests"].items() if pr["digests"].get(k) != v)
    return {"identical": not differ, "requests": len(base["digests"]), "differ": differ[:20],
            "n_differ": len(differ)}


def visible(r: dict) -> bool:
    """Does the mutant change a picture the gl backend makes for a request the project knows (a
    reference's or the atlas's)? The references' own pixels decide where they changed; else the
    gl probe (gl_requests_changed)."""
    return bool(r.get("pixels_changed_on_references") or r.get("gl_requests_changed"))


def kill_rates(rows: list[dict]) -> dict:
    """Of the non-equivalent mutants, the share the references alone catch, per mode, before and
    after; and the same over those that change a gl picture of a known request (visible)."""
    live = [r for r in rows if r["status"] != "equivalent"]
    seen = [r for r in live if visible(r)]
    out = {"mutants": len(rows), "non_equivalent": len(live), "visible_on_gl": len(seen),
           "killed_by_suite": sum(r["status"] == "killed" for r in live),
           "survived": [r["name"] for r in rows if r["status"] == "survived"],
           "equivalent": [r["name"] for r in rows if r["status"] == "equivalent"],
           "visible_on_gl_but_missed_by_references": [r["name"] for r in seen if not r["references"]["exact"]["after"]]}
    for mode in MODES:
        for when in ("before", "after"):
            n = sum(bool(r["references"][mode][when]) for r in live)
            k = sum(bool(r["references"][mode][when]) for r in seen)
            out[f"references_{mode}_{when}"] = {"caught": n, "of": len(live), "caught_of_visible": k,
                                                "visible": len(seen)}
    return out


def known_requests(clean: Path, tmp: Path) -> Path:
    """In the clean copy: the atlas's render requests (collect_atlas), pickled into tmp."""
    known = tmp / "atlas.pickle"
    r = run_python(clean, ["-c", "import sys; from shadelab.bench.mutation import collect_atlas; "
                                 "collect_atlas(sys.argv[1])", str(known)], timeout=1800)
    if r.returncode != 0:
        raise MutantError(f"collecting the atlas's requests failed: {r.stderr.strip()[-300:]}")
    return known


def save(out: Path, data: dict) -> None:
    """mutation.json and the page made from it."""
    from shadelab.output import files

    files.write_json(out / "mutation.json", data)
    (out / "index.html").write_text(page(data))


@contextlib.contextmanager
def two_copies():
    """(tmp, clean, copy): a temporary folder holding two clean copies of the tree, one kept
    clean, one for the mutants; removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="shadelab-mutation-") as tmpdir:
        tmp = Path(tmpdir)
        yield tmp, clean_copy(ROOT, tmp / "clean"), clean_copy(ROOT, tmp / "copy")


def earlier_run(out: Path) -> tuple[dict, dict[str, Mutant]]:
    """An earlier run's mutation.json, and the catalogue's mutants by name."""
    return json.loads((out / "mutation.json").read_text()), {mm.name: mm for mm in catalogue(ROOT)}


def finish_pass(out: Path, data: dict, name: str, t0: float) -> dict:
    """The kill rates again, the pass's seconds, and the JSON and page saved."""
    data["summary"] = kill_rates(data["mutants"])
    data[f"{name}_pass_seconds"] = round(time.time() - t0, 1)
    save(out, data)
    return data


def references_pass(out: Path, log=sys.stderr) -> dict:
    """Judge the mutants of an earlier run's mutation.json that the references missed in a mode
    against today's references again (the set grew since; a mutant caught in both modes stays
    caught): their reference verdicts per mode are replaced, and where the references now
    catch a mutant they missed, the failing reference's image test is run (pytest, CI mode) to
    record the test that kills it among the references (killed_by_references)."""
    data, by_name = earlier_run(out)
    t0 = time.time()
    with two_copies() as (tmp, clean, copy):
        base = run_probe(clean, tmp)
        if "crashed" in base or not all(all(v.values()) for v in base["references"].values()):
            raise MutantError(f"the clean tree does not pass its own references: {base}")
        (tmp / "clean-probe.json").write_text(json.dumps(base))
        for row in data["mutants"]:
            mm = by_name[row["name"]]
            row["where"] = locate(clean, mm)
            row["mistake"] = mm.mistake
            if row["status"] == "equivalent":
                row["equivalent_because"] = mm.equivalent or "(no reason in the catalogue: look at it)"
            missed = not row["references"]["exact"]["after"]
            if not missed and row["references"]["portable"]["after"]:
                continue                   # caught in both modes already: more references change nothing
            apply(copy, mm)
            try:
                pr = run_probe(copy, tmp, clean=tmp / "clean-probe.json")
                if "crashed" not in pr:
                    row["references"] = reference_verdicts(pr["references"])
                    row["pixels_changed_on_references"] = any(
                        pr["digests"].get(k) != v for k, v in base["digests"].items() if k.startswith("gl:"))
                    failing = row["references"]["exact"]["failing"]
                    if missed and failing:
                        t = run_pytest(copy, [f"tests/test_images.py::test_image_matches_reference[{failing[0]}]"])
                        row["killed_by_references"] = t["first_failure"]
            finally:
                restore(copy, clean, mm)
            print(f"{row['name']}: references exact {row['references']['exact']['after']}, portable "
                  f"{row['references']['portable']['after']}", file=log, flush=True)
    data["references_after"] = sorted(base["references"])
    return finish_pass(out, data, "references", t0)


def equivalence_pass(out: Path, log=sys.stderr) -> dict:
    """Check the equivalent mutants of an earlier run's mutation.json again over today's known
    requests (the references grew since): one that now changes a picture runs the rest of the
    suite (CI mode, -x) and becomes killed or survived."""
    data, by_name = earlier_run(out)
    t0 = time.time()
    with two_copies() as (tmp, clean, copy):
        known = known_requests(clean, tmp)
        base = run_probe(clean, tmp, known)
        (tmp / "clean-probe.json").write_text(json.dumps(base))
        for row in [r for r in data["mutants"] if r["status"] == "equivalent"]:
            mm = by_name[row["name"]]
            locate(clean, mm)
            apply(copy, mm)
            try:
                eq = equivalence(copy, tmp, base, known)
                row["equivalence"] = eq
                if eq["identical"]:
                    row["equivalent_because"] = mm.equivalent or "(no reason in the catalogue: look at it)"
                else:
                    files = [f for f in suite_files(copy, mm.tests) if f != "tests/test_images.py"]
                    t = run_pytest(copy, ["tests/test_images.py", *files])
                    row["pytest"] = row.get("pytest", []) + [{"targets": "the whole suite", **t}]
                    row["status"], row["killed_by"] = ("survived", None) if t["passed"] else ("killed",
                                                                                              t["first_failure"])
                    row.pop("equivalent_because", None)
            finally:
                restore(copy, clean, mm)
            print(f"{row['name']}: {row['status']}", file=log, flush=True)
    data["known_requests"] = len(base["digests"])
    return finish_pass(out, data, "equivalence", t0)


def visibility_pass(out: Path, log=sys.stderr) -> dict:
    """For the mutants of an earlier run's mutation.json that the references miss and that have
    no gl probe yet: the gl probe alone (apply, render every known gl request, restore)."""
    data, by_name = earlier_run(out)
    todo = [r for r in data["mutants"] if not r["references"]["exact"]["after"] and "gl_requests_changed" not in r]
    t0 = time.time()
    with two_copies() as (tmp, clean, copy):
        known = known_requests(clean, tmp)
        base = run_probe(clean, tmp, known, gl_only=True)
        (tmp / "clean-probe.json").write_text(json.dumps(base))
        for row in todo:
            mm = by_name[row["name"]]
            locate(clean, mm)
            apply(copy, mm)
            try:
                vis = run_probe(copy, tmp, known, clean=tmp / "clean-probe.json", gl_only=True)
            finally:
                restore(copy, clean, mm)
            row["gl_requests_changed"] = None if "crashed" in vis else sorted(
                k for k, v in vis["digests"].items() if base["digests"].get(k) != v)
            print(f"{row['name']}: {len(row['gl_requests_changed'] or [])} gl requests changed", file=log, flush=True)
    return finish_pass(out, data, "visibility", t0)


def campaign(out: Path, only: list[str] | None, generate: bool, full_suite: bool = True,
             log=sys.stderr, reference_dir: Path | None = None, before: tuple = BEFORE) -> dict:
    """The campaign; reference_dir and before (the set the kill rate "before" is of) let a test
    run it over a subset of the references."""
    REFERENCE_DIR["path"] = reference_dir
    t0 = time.time()
    mutants = catalogue(ROOT, generate)
    if only:
        names = {mm.name for mm in mutants}
        unknown = [n for n in only if n not in names]
        if unknown:
            raise MutantError(f"unknown mutant {', '.join(unknown)}")
        mutants = [mm for mm in mutants if mm.name in only]
    for mm in mutants:                                   # every snippet found before anything runs
        locate(ROOT, mm)
    rows = []
    with two_copies() as (tmp, clean, copy):
        known = None
        if full_suite:
            known = known_requests(clean, tmp)
        base = run_probe(clean, tmp, known)
        if "crashed" in base or not all(all(v.values()) for v in base["references"].values()):
            raise MutantError(f"the clean tree does not pass its own references: {base}")
        (tmp / "clean-probe.json").write_text(json.dumps(base))
        print(f"clean tree: {len(base['references'])} references pass; {len(base['digests'])} requests known "
              f"({time.time() - t0:.0f} s)", file=log, flush=True)
        for i, mm in enumerate(mutants, 1):
            row = judge(mm, copy, clean, tmp, base, known, full_suite, before)
            rows.append(row)
            refs = " ".join(f"{m}:{'B' if row['references'][m]['before'] else '-'}"
                            f"{'A' if row['references'][m]['after'] else '-'}" for m in MODES)
            print(f"[{i}/{len(mutants)}] {mm.name}: {row['status']}"
                  f"{' by ' + row['killed_by'] if row['killed_by'] else ''}; references {refs}; "
                  f"{row['seconds']} s", file=log, flush=True)
            _write(out, rows, base, t0, False, before)
    return _write(out, rows, base, t0, True, before)


def _write(out: Path, rows: list[dict], base: dict, t0: float, done: bool, before: tuple = BEFORE) -> dict:
    from shadelab.qa.manifest import environment

    env = environment()
    data = {"done": done, "seconds": round(time.time() - t0, 1), "cores": os.cpu_count(),
            "machine": {"renderer": env["renderer"], "mesa_version": env["mesa_version"], "cpu": env["cpu_model"]},
            "references_before": [n for n in before if n in base["references"]],
            "references_after": sorted(base["references"]),
            "known_requests": len(base["digests"]), "summary": kill_rates(rows), "mutants": rows}
    out.mkdir(parents=True, exist_ok=True)
    save(out, data)
    return data


# ------------------------------------------------------------------------------ the page

CSS = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 16px; max-width: 1240px; }
table { border-collapse: collapse; width: 100%; table-layout: fixed; }
th, td { border-bottom: 1px solid #ddd; padding: 3px 5px; text-align: left; vertical-align: top;
         overflow-wrap: anywhere; }
th { background: #f3f3f3; position: sticky; top: 0; }
td.killed { color: #075; } td.survived { color: #b00; font-weight: bold; } td.equivalent { color: #a60; }
td.yes { color: #075; } td.no { color: #999; }
code { font-size: 12px; }
.summary td { border: none; padding: 1px 8px 1px 0; }
"""


def _pct(d: dict) -> str:
    return html.escape(f"{d['caught']}/{d['of']} ({100.0 * d['caught'] / max(d['of'], 1):.0f}%)")


def page(data: dict) -> str:
    """DIR/index.html from DIR/mutation.json's data (--page reads it back from the file): every
    value from it escaped, in text and in quoted attributes."""
    s = data["summary"]

    def e(x) -> str:
        return html.escape(str(x), quote=True)

    rates = "".join(
        f"<tr><td>{e(mode)}</td><td>{_pct(s[f'references_{mode}_before'])}</td>"
        f"<td>{_pct(s[f'references_{mode}_after'])}</td>"
        f"<td>{e(s[f'references_{mode}_before']['caught_of_visible'])}/{e(s[f'references_{mode}_before']['visible'])}"
        f"</td><td>{e(s[f'references_{mode}_after']['caught_of_visible'])}/{e(s[f'references_{mode}_after']['visible'])}"
        "</td></tr>"
        for mode in MODES)
    rows = []
    for r in data["mutants"]:
        where = "<br>".join(f"<code>{e(w['path'])}:{e(w['line'])}</code>" for w in r["where"])
        status = e(r["status"]) + (f": <code>{e(r['killed_by'])}</code>" if r.get("killed_by") else "")
        if r["status"] == "equivalent":
            status += f"<br>{e(r.get('equivalent_because', ''))}"
        if r.get("killed_by_references"):
            status += f"<br><small>the references: <code>{e(r['killed_by_references'])}</code></small>"
        if r.get("gl_requests_changed") is not None and not r["references"]["exact"]["after"]:
            n = len(r["gl_requests_changed"])
            status += f"<br><small>{n} gl picture{'s' if n != 1 else ''} of known requests changed</small>"
        refs = "".join(f"<td class=\"{'yes' if r['references'][mm][w] else 'no'}\">"
                       f"{'caught' if r['references'][mm][w] else '-'}</td>"
                       for mm in MODES for w in ("before", "after"))
        rows.append(f"<tr><td><b>{e(r['name'])}</b></td><td>{where}</td><td>{e(r['mistake'])}</td>"
                    f"<td class=\"{e(r['status'])}\">{status}</td>{refs}<td>{r['seconds']:.0f}</td></tr>")
    from shadelab.bench.mutants import NOT_FOR_REFERENCES
    killer = {r["name"]: r.get("killed_by") or "-" for r in data["mutants"]}
    gaps = "".join(f"<li><b>{e(n)}</b> (killed by <code>{e(killer[n])}</code>): "
                   f"{e(NOT_FOR_REFERENCES.get(n, 'no reason given'))}</li>"
                   for n in s.get("visible_on_gl_but_missed_by_references", []))
    eq = "".join(f"<li><b>{e(r['name'])}</b>: {e(r.get('equivalent_because', ''))}</li>"
                 for r in data["mutants"] if r["status"] == "equivalent") or "<li>none</li>"
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>shadelab mutation campaign</title>
<style>{CSS}</style></head><body>
<h1>Mutation campaign</h1>
<p>{e(s['mutants'])} mutants of the code that makes pixels ({'complete' if data['done'] else 'in progress'},
{data['seconds'] / 60:.1f} min on {e(data['cores'])} cores, {e(data['machine']['renderer'])}, Mesa
{e(data['machine']['mesa_version'])}): {e(s['killed_by_suite'])} killed by the suite in CI mode,
{len(s['survived'])} survived, {len(s['equivalent'])} equivalent. {e(data['known_requests'])} known requests
checked for equivalence.</p>
<h2>The references alone</h2>
<p>The share of the non-equivalent mutants each reference set catches alone, judged as the image tests
judge (shadelab.qa.manifest), and of those that change a picture the gl backend makes for a known request
(the references' and the atlas's; the references are gl renders, so a mutant of the NumPy rasterizer,
maths/lighting.py, the plain profile or the witness is outside their reach and left to the rest of the suite).</p>
<table class=summary style="width:auto"><tr><th>mode</th><th>before ({len(data['references_before'])} references)</th>
<th>after ({len(data['references_after'])})</th><th>before, of those visible on gl</th>
<th>after, of those visible on gl</th></tr>
{rates}</table>
<h3>Visible on gl, missed by the references</h3><ul>{gaps or "<li>none</li>"}</ul>
<h2>Equivalent mutants</h2><ul>{eq}</ul>
<h2>Every mutant</h2>
<table><colgroup><col style="width:14%"><col style="width:17%"><col style="width:22%"><col style="width:23%">
<col style="width:5%"><col style="width:5%"><col style="width:5%"><col style="width:5%"><col style="width:4%">
</colgroup>
<tr><th>mutant</th><th>file:line</th><th>the mistake</th><th>verdict (first killing test)</th>
<th>exact, before</th><th>exact, after</th><th>portable, before</th><th>portable, after</th><th>s</th></tr>
{''.join(rows)}</table></body></html>
"""


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="scripts/mutation", description="The mutation campaign over the code that "
                                "makes pixels: killed by which test, and whether the references alone catch it.")
    p.add_argument("--out", default="test-output/mutation", metavar="DIR",
                   help="where mutation.json and index.html go (default test-output/mutation)")
    p.add_argument("--only", default="", metavar="A,B", help="only these mutants")
    p.add_argument("--no-generated", action="store_true", help="the hand-written mutants only")
    p.add_argument("--references-only", action="store_true",
                   help="the image tests alone: no rest of the suite, no equivalence check")
    p.add_argument("--list", action="store_true", help="list the catalogue (name, file:line, mistake) and stop")
    p.add_argument("--rejudge-references", action="store_true",
                   help="judge DIR/mutation.json's mutants against today's references again (after adding some)")
    p.add_argument("--page", action="store_true", help="write DIR/index.html again from DIR/mutation.json")
    p.add_argument("--recheck-equivalent", action="store_true",
                   help="check DIR/mutation.json's equivalent mutants again over today's known requests")
    p.add_argument("--visibility", action="store_true",
                   help="complete DIR/mutation.json: the gl probe for mutants the references miss that have none")
    args = p.parse_args(argv)
    try:
        if args.list:
            for mm in catalogue(ROOT, not args.no_generated):
                w = locate(ROOT, mm)
                print(f"{mm.name}  {', '.join(x['path'] + ':' + str(x['line']) for x in w)}  {mm.mistake}")
            return 0
        if args.page:
            (Path(args.out) / "index.html").write_text(page(json.loads((Path(args.out) / "mutation.json").read_text())))
            return 0
        if args.visibility or args.rejudge_references or args.recheck_equivalent:
            run = visibility_pass if args.visibility else equivalence_pass if args.recheck_equivalent else \
                references_pass
            data = run(Path(args.out))
            print(json.dumps(data["summary"], indent=1))
            return 0
        data = campaign(Path(args.out), [n for n in args.only.split(",") if n] or None, not args.no_generated,
                        not args.references_only)
    except MutantError as e:
        print(f"shadelab: error: {e}", file=sys.stderr)
        return 2
    s = data["summary"]
    print(json.dumps({k: v for k, v in s.items()}, indent=1))
    return 1 if s["survived"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
