"""The mutation campaign's verdicts (shadelab.bench.mutation): one mutant judged in its copy of the
tree, in this order, stopping where it is killed:

1. the reference images alone (shadelab.bench.mutation_probe): a render byte-identical to the
   clean tree's passes as the clean one does, and each mode stops at its first failing
   reference, the BEFORE set first (so `failing` names the first, not all);
2. the suite as CI runs it (shadelab.bench.mutation_pytest): where the references catch it, the
   first failing reference's image test alone (its pytest id is the killer); otherwise the
   mutant's likely killers first, then the rest of the suite, until one fails;
3. a mutant no test kills is checked for equivalence: byte-identical renders of every request
   the project knows (the references' requests on gl, numpy and legacy, and every render the
   atlas makes, `shadelab atlas --quick`), against the clean tree's.

And the kill rates over a campaign's rows.
"""

from __future__ import annotations

import time
from pathlib import Path

from shadelab.bench.mutants import Mutant
from shadelab.bench.mutation_copies import apply, locate, restore
from shadelab.bench.mutation_probe import BEFORE, MODES, run_probe
from shadelab.bench.mutation_pytest import run_pytest, suite_files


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
