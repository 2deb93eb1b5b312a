"""scripts/update-references: rewrite only the references that are missing or fail against a fresh
render, say for each what changed and by how much; --measure measures the drift again
(shadelab.qa.references) and derives both modes' thresholds from it; --mesa says which Mesa
renders here and so which mode the image tests use.

    python -m shadelab.qa.update [--measure] [--dry-run] [--mesa] [NAME ...]
"""

from __future__ import annotations

import argparse
import sys
from typing import TextIO

from shadelab.errors import UsageError
from shadelab.qa import compare as C
from shadelab.qa.manifest import (
    compare_with_reference_entry,
    environment,
    gl_samples,
    has_reference_set,
    image_mode,
    load_manifest,
    reference_dir,
    save_manifest,
    today,
)
from shadelab.qa.references import (
    largest_per_scene,
    measure,
    reference_requests,
    render_command,
    render_request,
    summarize,
    thresholds_for,
)


def mesa_report() -> str:
    """One line: the renderer and Mesa here, whether the manifest's references were made with the
    same, and so which mode the image tests use here."""
    here = environment()
    manifest = load_manifest() if has_reference_set() else {}
    made = manifest.get("drift", {}).get("environment", {})
    line = f"Mesa {here['mesa_version'] or '?'} ({here['renderer']})"
    if not made:
        return f"{line}; no reference manifest to compare with"
    mode, _ = image_mode(manifest)
    if (made.get("mesa_version"), made.get("renderer")) == (here["mesa_version"], here["renderer"]):
        return f"{line}: the references were made with this Mesa; the image tests use {mode} mode"
    return (f"{line}; the references were made with Mesa {made.get('mesa_version')} ({made.get('renderer')}): "
            f"the image tests use {mode} mode (edges excused)")


ENTRY_KEYS = ("file", "request", "command", "renderer", "gl_version", "mesa_version", "cpu_vendor", "cpu_model",
              "date", "samples", "thresholds", "drift")


def update(names: list[str], remeasure: bool = False, dry_run: bool = False, out: TextIO = sys.stdout) -> int:
    directory = reference_dir()
    directory.mkdir(parents=True, exist_ok=True)
    manifest = load_manifest(directory)          # other top-level keys ride along untouched
    images = manifest.setdefault("images", {})
    requests = reference_requests()
    known = {r["name"] for r in requests}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UsageError(f"unknown reference {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    chosen = [r for r in requests if not names or r["name"] in names]

    # every reference's drift rows: measured now, or as the manifest holds them
    rows = {n: images[n]["drift"] for n in known if n in images and any("edges" in r for r in images[n]["drift"])}
    two_modes = "modes" in manifest.get("drift", {})
    todo = requests if (remeasure or not two_modes) else [r for r in requests if r["name"] not in rows]
    fresh = {}
    if todo:
        fresh, skipped = measure(todo, out)
        rows.update(fresh)
        manifest["drift"] = summarize({n: rows[n] for n in known if n in rows}, skipped)
        print("largest drift per source and scene:", file=out)
        for line in largest_per_scene(rows):
            print(line, file=out)
    drift = manifest["drift"]
    env = environment()
    samples = gl_samples()

    counts = {"added": 0, "changed": 0, "unchanged": 0}
    for req in chosen:
        name, file = req["name"], req["name"] + ".png"
        path = directory / file
        new = render_request(req)
        th = thresholds_for(rows[name], drift)
        if path.exists() and name in images:
            c, _, _ = compare_with_reference_entry(images[name] | {"thresholds": th}, new, directory)
            if c.passed:
                counts["unchanged"] += 1
                images[name]["thresholds"] = th           # the thresholds follow the measurement
                images[name]["samples"] = samples
                for old in ("multisampling", "text"):     # literals earlier manifests carried
                    images[name].pop(old, None)
                if name in fresh:
                    images[name]["drift"] = fresh[name]
                print(f"unchanged {name}: {c.summary()}", file=out)
                continue
            status, how = "changed", c.summary()
        elif path.exists():
            status, how = "changed", "not in the manifest"
        else:
            status, how = "added", "no reference yet"
        counts[status] += 1
        print(f"{status} {name}: {how}" + (" (dry run: not written)" if dry_run else ""), file=out)
        if dry_run:
            continue
        C.write_pixels(path, new)
        h, w = new.shape[:2]
        images[name] = {k: v for k, v in images.get(name, {}).items() if k not in ENTRY_KEYS} | {
            "file": file,
            "request": {"scene": req["scene"], "overrides": req["overrides"], "backend": req["backend"],
                        "platform": req["platform"], "size": [w, h], "float_target": False},
            "command": render_command(req),
            "renderer": env["renderer"], "gl_version": env["gl_version"], "mesa_version": env["mesa_version"],
            "cpu_vendor": env["cpu_vendor"], "cpu_model": env["cpu_model"], "date": today(),
            "samples": samples,
            "thresholds": th,
            "drift": rows[name],
        }
    for name in sorted(set(images) - known):
        print(f"stale {name}: in the manifest but no longer requested (left alone)", file=out)
    manifest["images"] = dict(sorted(images.items()))
    if not dry_run:
        save_manifest(manifest, directory)
    print(f"{counts['added']} added, {counts['changed']} changed, {counts['unchanged']} unchanged"
          + (" (dry run)" if dry_run else ""), file=out)
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="scripts/update-references",
                                description="Rewrite only the references that are missing or fail; say by how much.")
    p.add_argument("names", nargs="*", metavar="NAME", help="only these references (default: all)")
    p.add_argument("--measure", action="store_true",
                   help="measure the drift again (every source, both modes) and derive the thresholds from it")
    p.add_argument("--dry-run", action="store_true", help="say what would change, write nothing")
    p.add_argument("--mesa", action="store_true",
                   help="only say which Mesa renders here, whether the references were made with it, "
                        "and so which mode the image tests use")
    args = p.parse_args(argv)
    try:
        if args.mesa:
            print(mesa_report())
            return 0
        return update(args.names, args.measure, args.dry_run)
    except UsageError as e:
        print(f"update-references: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
