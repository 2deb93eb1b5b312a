"""The mutation campaign over the read-outs (shadelab.bench.mutation --readout): the code that
computes a number or a verdict a person reads (compare's verdict and thresholds, check's pass
rule, the pixel inspector's read-out, the checker's judging and tolerances and the page's port of
them, the bench's headline ratios), the catalogue's READOUT mutants and the operator mutants
generated over READOUT_FUNCTIONS (shadelab.bench.mutants).

No picture changes under these mutants, so neither the reference images nor the render digests
judge them. Each is applied to a copy of the tree and the suite run as CI runs it (CI=true,
pytest -x): its likely killers first, one file at a time, then the rest of the suite. One that no test kills is
equivalent only where the catalogue shows why in words; else it survived.

DIR/readout.json and DIR/readout.html: per area killed, equivalent (with its reason), survived;
per mutant its file and line, the mistake, the first test that kills it, its time.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from shadelab import templates
from shadelab.bench.mutants import Mutant, readout_catalogue
from shadelab.bench.mutation_copies import ROOT, MutantError, apply, locate, restore, two_copies
from shadelab.bench.mutation_pytest import run_pytest, suite_files
from shadelab.output import files


def judge_readout(mutant: Mutant, copy: Path, clean: Path, full_suite: bool = True) -> dict:
    """One read-out mutant: its likely killers, then (unless killed, and with full_suite) the rest
    of the suite; equivalent where the whole suite passes and the catalogue says why."""
    t0 = time.time()
    row = {"name": mutant.name, "mistake": mutant.mistake, "area": mutant.area, "generated": mutant.generated,
           "where": locate(clean, mutant),
           "edits": [{"path": p, "original": o, "replacement": r} for p, o, r in mutant.edits]}
    apply(copy, mutant)
    try:
        every = suite_files(copy, mutant.tests)
        first = [f for f in every if f in mutant.tests]
        runs = []
        for f in first:                      # one at a time: the quick property tests come first
            runs.append({"targets": f, **run_pytest(copy, [f])})
            if not runs[-1]["passed"]:
                break
        if all(r["passed"] for r in runs) and full_suite:
            rest = [f for f in every if f not in first]
            runs.append({"targets": "the rest of the suite", **run_pytest(copy, rest)})
    finally:
        restore(copy, clean, mutant)
    failed = next((r for r in runs if not r["passed"]), None)
    clean_fails = None
    if failed and failed["targets"] == "the rest of the suite" and (failed["first_failure"] or "").startswith("tests/"):
        # not one of its likely killers: a kill only where the clean copy passes that file
        again = run_pytest(clean, [failed["first_failure"].split("::")[0]])
        clean_fails = None if again["passed"] else again["first_failure"]
    if failed and failed.get("timed_out"):
        status = "not judged: pytest timed out"
    elif clean_fails:
        status = "not judged: the clean copy fails its killer too"
    elif failed:
        status = "killed"
    elif full_suite and mutant.equivalent:
        status = "equivalent"
    else:
        status = "survived" if full_suite else "not killed by its likely killers"
    row.update(status=status, killed_by=failed["first_failure"] if status == "killed" else None, pytest=runs,
               seconds=round(time.time() - t0, 1))
    if clean_fails:
        row["clean_fails"] = clean_fails
    if status == "equivalent":
        row["equivalent_because"] = mutant.equivalent
    elif failed and mutant.equivalent:
        row["expected_equivalent_but"] = mutant.equivalent
    return row


def by_area(rows: list[dict]) -> dict:
    """{area: {"mutants", "killed", "equivalent": [{name, because}], "survived", "not_judged",
    "not_found": [names]}}: not judged, a kill the clean copy does not confirm; not found, a mutant
    whose snippet is no longer in its file exactly once (the catalogue must be re-anchored)."""
    out: dict = {}
    for r in rows:
        a = out.setdefault(r["area"], {"mutants": 0, "killed": 0, "equivalent": [], "survived": [],
                                       "not_judged": [], "not_found": []})
        a["mutants"] += 1
        if r["status"] == "not found":
            a["not_found"].append(r["name"])
        elif r["status"] == "killed":
            a["killed"] += 1
        elif r["status"] == "equivalent":
            a["equivalent"].append({"name": r["name"], "because": r["equivalent_because"]})
        elif r["status"] == "survived":
            a["survived"].append(r["name"])
        else:
            a["not_judged"].append(r["name"])
    return out


def summary(rows: list[dict], t0: float, done: bool, full_suite: bool) -> dict:
    """readout.json's data: the rows so far, per area, the survivors and the mutants not found."""
    return {"done": done, "seconds": round(time.time() - t0, 1), "cores": os.cpu_count(), "full_suite": full_suite,
            "areas": by_area(rows), "mutants": rows,
            "survived": [r["name"] for r in rows if r["status"] == "survived"],
            "not_found": [r["name"] for r in rows if r["status"] == "not found"]}


def save(out: Path, data: dict) -> None:
    files.write_json(out / "readout.json", data)
    files.write_text(out / "readout.html", page(data))


def page(data: dict) -> str:
    """DIR/readout.html from DIR/readout.json's data (the template mutation-readout.html)."""
    return templates.render("mutation-readout.html", data=data, minutes=f"{data['seconds'] / 60:.1f}",
                            areas=sorted(data["areas"].items()), mutants=data["mutants"])


def together(mutants: list[Mutant]) -> Mutant:
    """Mutants in different files as one: their edits applied at once, their likely killers in
    turn. For mutants that no test is expected to kill (equivalent ones), the rest of the suite
    runs once for all of them; each was first run alone against its own likely killers."""
    if len({p for mm in mutants for p, _, _ in mm.edits}) != sum(len(mm.edits) for mm in mutants):
        raise MutantError("mutants judged together must edit different files")
    tests = tuple(dict.fromkeys(t for mm in mutants for t in mm.tests))
    return Mutant(" + ".join(mm.name for mm in mutants), "; ".join(mm.mistake for mm in mutants), mutants[0].area,
                  tuple(e for mm in mutants for e in mm.edits), tests, " / ".join(mm.equivalent for mm in mutants))


def readout_campaign(out: Path, only: list[str] | None = None, generate: bool = True, full_suite: bool = True,
                     log=sys.stderr, committed: bool = False, joint: bool = False) -> dict:
    """The read-out mutants judged one after another in a copy of the tree (with `committed`, of
    its last commit); DIR/readout.json and DIR/readout.html written after each. With `joint`,
    the mutants of `only` are judged together (together()), and each gets the joint verdict."""
    t0 = time.time()
    mutants = readout_catalogue(ROOT, generate)
    if only:
        unknown = sorted(set(only) - {mm.name for mm in mutants})
        if unknown:
            raise MutantError(f"unknown mutant {', '.join(unknown)}")
        mutants = [mm for mm in mutants if mm.name in only]
    if joint:
        with two_copies(committed) as (_, clean, copy):
            row = judge_readout(together(mutants), copy, clean, full_suite)
        rows = []
        for mm in mutants:
            mine = {**row, "name": mm.name, "mistake": mm.mistake, "area": mm.area, "judged_with": row["name"],
                    "where": locate(ROOT, mm)}
            if mine["status"] == "equivalent":
                mine["equivalent_because"] = mm.equivalent
            rows.append(mine)
        data = summary(rows, t0, True, full_suite)
        out.mkdir(parents=True, exist_ok=True)
        save(out, data)
        return data
    rows: list[dict] = []
    data: dict = {}
    with two_copies(committed) as (_, clean, copy):
        for mm in mutants:          # a snippet not found (its file edited since) is named and not run
            try:
                locate(clean, mm)
            except MutantError as e:
                rows.append({"name": mm.name, "mistake": mm.mistake, "area": mm.area, "generated": mm.generated,
                             "where": [], "status": "not found", "not_found": str(e), "killed_by": None,
                             "seconds": 0.0})
                print(f"{mm.name}: not found: {e}", file=log, flush=True)
        mutants = [mm for mm in mutants if mm.name not in {r["name"] for r in rows}]
        for i, mm in enumerate(mutants, 1):
            row = judge_readout(mm, copy, clean, full_suite)
            rows.append(row)
            print(f"[{i}/{len(mutants)}] {mm.name}: {row['status']}"
                  f"{' by ' + row['killed_by'] if row['killed_by'] else ''}; {row['seconds']} s", file=log, flush=True)
            data = summary(rows, t0, i == len(mutants), full_suite)
            out.mkdir(parents=True, exist_ok=True)
            save(out, data)
    if not mutants:
        data = summary(rows, t0, True, full_suite)
        out.mkdir(parents=True, exist_ok=True)
        save(out, data)
    return data


def merge(runs: list[dict], catalogue: list[Mutant]) -> dict:
    """Several runs' readout.json data as one: a mutant's row from the last run that judged it,
    its mistake, equivalence reason and file:line as the catalogue and the tree give them now; a
    row whose mutant left the catalogue is dropped (named in "dropped"). seconds: the runs'
    together."""
    by_name = {mm.name: mm for mm in catalogue}
    rows: dict = {}
    for data in runs:
        for r in data["mutants"]:
            rows[r["name"]] = dict(r)
    kept = []
    for r in rows.values():
        mm = by_name.get(r["name"])
        if mm is None:
            continue
        r["mistake"] = mm.mistake
        try:
            r["where"] = locate(ROOT, mm)                # where the snippet sits now
        except MutantError:
            pass
        if r["status"] == "equivalent":
            r["equivalent_because"] = mm.equivalent
        kept.append(r)
    order = {mm.name: i for i, mm in enumerate(catalogue)}
    kept.sort(key=lambda r: order[r["name"]])
    data = summary(kept, time.time(), all(d["done"] for d in runs), all(d["full_suite"] for d in runs))
    data["seconds"] = round(sum(d["seconds"] for d in runs), 1)
    data["runs"] = [{"seconds": d["seconds"], "mutants": len(d["mutants"]), "full_suite": d["full_suite"]}
                    for d in runs]
    data["dropped"] = sorted(set(rows) - set(by_name))
    return data

