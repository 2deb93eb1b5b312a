"""The mutation campaign's page, DIR/index.html (shadelab.bench.mutation), from DIR/mutation.json's
data: the template mutation.html (shadelab.templates) with the kill rates and each mutant's row."""

from __future__ import annotations

from shadelab import templates
from shadelab.bench.mutants import NOT_FOR_REFERENCES
from shadelab.bench.mutation_probe import MODES


def _pct(d: dict) -> str:
    return f"{d['caught']}/{d['of']} ({100.0 * d['caught'] / max(d['of'], 1):.0f}%)"


def _row(r: dict) -> dict:
    missed = not r["references"]["exact"]["after"]
    changed = r.get("gl_requests_changed")
    return {"name": r["name"], "where": r["where"], "mistake": r["mistake"], "status": r["status"],
            "killed_by": r.get("killed_by"), "equivalent_because": r.get("equivalent_because", ""),
            "killed_by_references": r.get("killed_by_references"),
            "gl_changed": len(changed) if changed is not None and missed else None,
            "caught": [bool(r["references"][mode][when]) for mode in MODES for when in ("before", "after")],
            "seconds": f"{r['seconds']:.0f}"}


def page(data: dict) -> str:
    """DIR/index.html from DIR/mutation.json's data (a file: every value the template escapes)."""
    s = data["summary"]
    rates = []
    for mode in MODES:
        rate = {when: s[f"references_{mode}_{when}"] for when in ("before", "after")}
        rates.append({"mode": mode, "before": _pct(rate["before"]), "after": _pct(rate["after"]),
                      **{f"visible_{w}": f"{r['caught_of_visible']}/{r['visible']}" for w, r in rate.items()}})
    killer = {r["name"]: r.get("killed_by") or "-" for r in data["mutants"]}
    gaps = [(n, killer[n], NOT_FOR_REFERENCES.get(n, "no reason given"))
            for n in s.get("visible_on_gl_but_missed_by_references", [])]
    return templates.render(
        "mutation.html", s=s, done=data["done"], minutes=f"{data['seconds'] / 60:.1f}", cores=data["cores"],
        machine=data["machine"], known_requests=data["known_requests"], rates=rates, gaps=gaps,
        references_before=len(data["references_before"]), references_after=len(data["references_after"]),
        equivalent=[r for r in data["mutants"] if r["status"] == "equivalent"],
        mutants=[_row(r) for r in data["mutants"]])
