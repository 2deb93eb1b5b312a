"""The mutation campaign's probe (shadelab.bench.mutation): a Python process in a copy of the tree
(shadelab.bench.mutation_copies) renders every reference request and judges it in exact and in
portable mode (shadelab.qa.manifest, the image tests' comparison, without FLIP), the set before
the added references first (BEFORE); with the atlas's requests (collect_atlas, run once in the
clean copy) it also takes the digests of every request the project knows, for the equivalence
check. run_probe starts it and reads its JSON back.
"""

from __future__ import annotations

import hashlib
import json
import pickle
import sys
import tempfile
from pathlib import Path

import shadelab
from shadelab import atlas
from shadelab.atlas import common
from shadelab.bench.mutation_copies import MutantError, run_python
from shadelab.qa import manifest as MAN
from shadelab.qa import references as REF

# the references the chapter's scenes had before the campaign added its own
BEFORE = tuple(f"{s}-{v}" for s in ("sphere", "shadow", "specular")
               for v in ("gouraud", "phong", "flat", "lighting-off", "angle-30", "light-moved")) \
    + ("specular-specular-off",)

MODES = ("exact", "portable")



# ------------------------------------------------------------------------------ in the copy

def _digest(px) -> str:
    return hashlib.sha256(memoryview(px.tobytes())).hexdigest()[:16]

def probe(out: str, clean: str = "", known: str = "", before: str = ",".join(BEFORE), gl_only: str = "") -> None:
    """In the copy: every reference request rendered and judged in both modes, and (with
    `known`, a pickle of atlas scenes) the digests of every request the project knows.
    `clean`: the clean tree's probe (JSON), whose references all pass: a render byte-identical
    to the clean one passes in both modes without comparing again, and one that passes the exact
    thresholds passes the portable ones, which are the exact ones off edges and more lenient at
    them (checked per reference, else compared)."""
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
        for k, (s, backend, float_target, plain) in enumerate(pickle.loads(Path(known).read_bytes())):
            if gl_only and (backend != "gl" or plain):
                continue
            if backend == "legacy" and s.stacks > s.slices and not s.mesh_path:
                # real GLU reads sinCache2a[stacks] uninitialised there (quad.c; the atlas's
                # sphere-poles): the witness's bytes are not a function of the request
                continue
            _digest_into(result, f"atlas{k}:{backend}{':plain' if plain else ''}",
                         lambda s=s, b=backend, f=float_target, p=plain: common.plain_gl(s) if p else
                         common.render(s, b, f))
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
    for mod in list(sys.modules.values()):
        if getattr(mod, "__name__", "").startswith("shadelab.atlas"):
            for attr, new in (("render", render), ("plain_gl", plain_gl)):
                if getattr(mod, attr, None) in (real_render, real_plain):
                    setattr(mod, attr, new)
    with tempfile.TemporaryDirectory() as tmp:
        atlas.run_atlas(list(atlas.MODES), True, Path(tmp), False)
    Path(out).write_bytes(pickle.dumps(calls))


# ------------------------------------------------------------------------------ from the campaign

def run_probe(copy: Path, tmp: Path, known: Path | None = None, clean: Path | None = None,
              before: tuple = BEFORE, gl_only: bool = False) -> dict:
    out = tmp / "probe.json"
    if out.exists():
        out.unlink()
    args = ["-c", "import sys; from shadelab.bench.mutation_probe import probe; probe(*sys.argv[1:])", str(out),
            str(clean or ""), str(known or ""), ",".join(before), "1" if gl_only else ""]
    r = run_python(copy, args)
    if r.returncode != 0 or not out.exists():
        return {"crashed": (r.stderr.strip().splitlines() or ["no message"])[-1][:300]}
    result = json.loads(out.read_text())
    if not Path(result["module"]).resolve().is_relative_to(copy.resolve()):
        raise MutantError(f"the probe imported shadelab from {result['module']}, not the copy {copy}")
    return result

def known_requests(clean: Path, tmp: Path) -> Path:
    """In the clean copy: the atlas's render requests (collect_atlas), pickled into tmp."""
    known = tmp / "atlas.pickle"
    r = run_python(clean, ["-c", "import sys; from shadelab.bench.mutation_probe import collect_atlas; "
                                 "collect_atlas(sys.argv[1])", str(known)], timeout=1800)
    if r.returncode != 0:
        raise MutantError(f"collecting the atlas's requests failed: {r.stderr.strip()[-300:]}")
    return known
