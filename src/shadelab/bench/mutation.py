"""The mutation campaign: would the suite have caught a real bug in the code that makes pixels?

    scripts/mutation [--out DIR] [--only NAME,...] [--no-generated] [--list]
    python -m shadelab.bench.mutation ...

Each mutant of the catalogue (shadelab.bench.mutants: one classic mistake, written as exact
snippets and their replacements) is applied to a clean copy of the tree and judged there, one
job per module:

    mutation_copies   the two copies of the tree (git's tracked and untracked, not ignored,
                      files), a mutant applied and undone, the environment of a process in a copy
    mutation_probe    the process in the copy: every reference rendered and judged in exact and
                      portable mode, and the digests of every request the project knows
    mutation_pytest   the suite as CI runs it in the copy (CI=true, pytest -x), in which order
    mutation_judge    one mutant's verdict: the references alone, then the suite, then the
                      equivalence check; the kill rates
    mutation_page     DIR/index.html from DIR/mutation.json (the template mutation.html)
    mutation          the passes over the catalogue and the command: the campaign, and three
                      that complete an earlier run's mutation.json (--rejudge-references,
                      --recheck-equivalent, --visibility)
    mutation_readout  the campaign over the read-outs (--readout): what a person reads, judged
                      by the suite alone (DIR/readout.json, readout.html)

DIR/mutation.json and DIR/index.html: per mutant its file and line (where the snippet sits
now), the mistake, killed by / survived / equivalent, its time, and per mode whether the
references alone catch it. A snippet that is not found exactly once stops the campaign with
the mutant's name (the catalogue must be re-anchored).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from shadelab.bench import mutation_copies, mutation_readout
from shadelab.bench.mutants import Mutant, catalogue, readout_catalogue
from shadelab.bench.mutation_copies import ROOT, MutantError, apply, locate, restore, two_copies
from shadelab.bench.mutation_judge import equivalence, judge, kill_rates, reference_verdicts
from shadelab.bench.mutation_page import page
from shadelab.bench.mutation_probe import BEFORE, MODES, known_requests, run_probe
from shadelab.bench.mutation_pytest import run_pytest, suite_files
from shadelab.bench.mutation_readout import readout_campaign
from shadelab.output import files
from shadelab.qa.manifest import environment


def save(out: Path, data: dict) -> None:
    """mutation.json and the page made from it."""
    files.write_json(out / "mutation.json", data)
    files.write_text(out / "index.html", page(data))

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
    mutation_copies.REFERENCE_DIR["path"] = reference_dir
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
    env = environment()
    data = {"done": done, "seconds": round(time.time() - t0, 1), "cores": os.cpu_count(),
            "machine": {"renderer": env["renderer"], "mesa_version": env["mesa_version"], "cpu": env["cpu_model"]},
            "references_before": [n for n in before if n in base["references"]],
            "references_after": sorted(base["references"]),
            "known_requests": len(base["digests"]), "summary": kill_rates(rows), "mutants": rows}
    out.mkdir(parents=True, exist_ok=True)
    save(out, data)
    return data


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
    p.add_argument("--readout", action="store_true",
                   help="the read-outs' mutants instead (shadelab.bench.mutation_readout): DIR/readout.json and "
                        "readout.html; with --references-only, their likely killers only")
    p.add_argument("--merge", default="", metavar="D1,D2",
                   help="with --readout: the runs' readout.json in these folders as one, in DIR (a later run's "
                        "verdict on a mutant replaces an earlier one's)")
    p.add_argument("--together", action="store_true",
                   help="with --readout --only: the named mutants (in different files) applied at once, the suite "
                        "run once for all of them (for equivalent ones, each first run alone on its likely killers)")
    p.add_argument("--committed", action="store_true",
                   help="with --readout: copy the last commit, not the working tree (others' edits in progress left "
                        "out)")
    args = p.parse_args(argv)
    try:
        if args.readout and args.merge:
            runs = [json.loads((Path(d) / "readout.json").read_text()) for d in args.merge.split(",") if d]
            data = mutation_readout.merge(runs, readout_catalogue(ROOT))
            Path(args.out).mkdir(parents=True, exist_ok=True)
            mutation_readout.save(Path(args.out), data)
            print(json.dumps({"areas": data["areas"], "survived": data["survived"], "dropped": data["dropped"]},
                             indent=1))
            return 1 if data["survived"] else 0
        if args.readout and not args.list:
            data = readout_campaign(Path(args.out), [n for n in args.only.split(",") if n] or None,
                                    not args.no_generated, not args.references_only, committed=args.committed,
                                    joint=args.together)
            print(json.dumps({"areas": data["areas"], "survived": data["survived"],
                              "not_found": data["not_found"]}, indent=1))
            if data["not_found"]:
                print(f"shadelab: error: {len(data['not_found'])} mutants not found, re-anchor them in the catalogue: "
                      f"{', '.join(data['not_found'])}", file=sys.stderr)
                return 2
            return 1 if data["survived"] else 0
        if args.list:
            lost = []
            for mm in (readout_catalogue if args.readout else catalogue)(ROOT, not args.no_generated):
                try:
                    w = locate(ROOT, mm)
                except MutantError as e:
                    lost.append(mm.name)
                    print(f"{mm.name}  NOT FOUND: {e}  {mm.mistake}")
                    continue
                print(f"{mm.name}  {', '.join(x['path'] + ':' + str(x['line']) for x in w)}  {mm.mistake}")
            if lost:
                raise MutantError(f"{len(lost)} mutants not found, re-anchor them in the catalogue: {', '.join(lost)}")
            return 0
        if args.page:
            out = Path(args.out)
            files.write_text(out / "index.html", page(json.loads((out / "mutation.json").read_text())))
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
