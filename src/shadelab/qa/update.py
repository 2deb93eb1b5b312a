"""scripts/update-references: rewrite only the references that are missing or fail against a fresh
render, say for each what changed and by how much; --measure measures the drift again
(shadelab.qa.references) and derives both modes' thresholds from it; --failing rewrites only the
references whose image test fails, printing each one's difference first; --from DIR applies a
candidate bundle a failing image run left (shadelab.qa.bundle), after checking it; --mesa says
which Mesa renders here and so which mode the image tests use.

    python -m shadelab.qa.update [--measure | --failing | --from DIR [--portable]] [--dry-run] [--mesa] [NAME ...]
"""

from __future__ import annotations

import argparse
import sys
from typing import TextIO

import numpy as np

from shadelab.errors import UsageError
from shadelab.names import plain_name
from shadelab.qa import bundle as B
from shadelab.qa import compare as C
from shadelab.qa.manifest import (
    PORTABLE,
    compare_with_reference_entry,
    environment,
    gl_samples,
    has_reference_set,
    image_mode,
    load_manifest,
    reference_dir,
    save_manifest,
    thresholds_of,
    today,
)
from shadelab.qa.pixeldiff import steps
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

    # every reference's drift rows: measured in this run, or as the manifest holds them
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


def difference(ref_px: np.ndarray, new: np.ndarray) -> str:
    """Where and by how much a fresh render differs from its reference, in words."""
    if ref_px.shape != new.shape:
        return f"size {ref_px.shape[1]}x{ref_px.shape[0]} -> {new.shape[1]}x{new.shape[0]}"
    d = steps(ref_px, new)
    ys, xs = np.nonzero(d)
    if not len(xs):
        return "no pixel differs"
    return (f"{len(xs)} px differ ({100.0 * len(xs) / d.size:.3f}%), max {int(d.max())}/255, mean "
            f"{d[d > 0].mean():.1f}/255 where they differ; over 1, 4, 16, 64 steps: "
            f"{', '.join(str(int((d > k).sum())) for k in (1, 4, 16, 64))}; within x {xs.min()}..{xs.max()}, "
            f"y {ys.min()}..{ys.max()} (row 0 at the top)")


def update_failing(names: list[str], dry_run: bool = False, out: TextIO = sys.stdout) -> int:
    """Rewrite only the references whose image test fails (tests/test_images.py: this run's mode,
    the manifest's thresholds), printing the difference of each before it is written. A missing
    reference is not added and nothing is measured: each rewritten entry keeps its thresholds and
    drift, and takes this run's render, command and environment."""
    import OpenImageIO as oiio

    directory = reference_dir()
    manifest = load_manifest(directory)
    images = manifest.get("images", {})
    requests = {r["name"]: r for r in reference_requests()}
    unknown = [n for n in names if n not in requests]
    if unknown:
        raise UsageError(f"unknown reference {', '.join(unknown)} (known: {', '.join(sorted(requests))})")
    mode, why = image_mode(manifest)
    print(f"judging in {mode} mode ({why})", file=out)
    env, samples = None, None
    counts = {"rewritten": 0, "passing": 0, "missing": 0}
    for name in names or sorted(requests):
        req, path = requests[name], directory / f"{name}.png"
        if name not in images or not path.exists():
            counts["missing"] += 1
            print(f"missing {name}: not added (--failing rewrites failing references only; run without it to add "
                  "missing ones)", file=out)
            continue
        new = render_request(req)
        c, ref, _ = compare_with_reference_entry(images[name], new, directory, flip=False, name=name, mode=mode)
        if c.passed:
            counts["passing"] += 1
            print(f"passes {name}: left alone", file=out)
            continue
        counts["rewritten"] += 1
        ref_px = np.asarray(ref.get_pixels(oiio.UINT8))[..., :3]
        print(f"fails {name}: {c.reason}; {c.summary()}", file=out)
        print(f"  difference: {difference(ref_px, new)}", file=out)
        if dry_run:
            print(f"  (dry run: {file_name(name)} not written)", file=out)
            continue
        env = env or environment()
        samples = samples if samples is not None else gl_samples()
        C.write_pixels(path, new)
        h, w = new.shape[:2]
        images[name] = images[name] | {
            "request": {"scene": req["scene"], "overrides": req["overrides"], "backend": req["backend"],
                        "platform": req["platform"], "size": [w, h], "float_target": False},
            "command": render_command(req), "renderer": env["renderer"], "gl_version": env["gl_version"],
            "mesa_version": env["mesa_version"], "cpu_vendor": env["cpu_vendor"], "cpu_model": env["cpu_model"],
            "date": today(), "samples": samples}
        print(f"  wrote {file_name(name)}", file=out)
    if counts["rewritten"] and not dry_run:
        save_manifest(manifest, directory)
    print(f"{counts['rewritten']} failing rewritten, {counts['passing']} passing left alone, {counts['missing']} "
          "missing not added" + (" (dry run)" if dry_run else ""), file=out)
    return 0


STACK = ("renderer", "mesa_version")      # what makes two stacks' pictures the same, byte for byte


def apply_bundle(folder: str, portable: bool = False, dry_run: bool = False, out: TextIO = sys.stdout) -> int:
    """Apply a candidate bundle (shadelab.qa.bundle): every check first, then the pictures and the
    manifest's entries. Refused, with nothing written: a bundle edited after it was made, a picture
    for a reference the manifest does not hold, a reference that changed since the bundle's run
    compared with it, and a bundle from another renderer or Mesa than the references' unless
    --portable, which takes such a picture only when it passes the references' portable thresholds
    against a render of its request here (the code's picture, up to the stacks' drift)."""
    directory = reference_dir()
    manifest = load_manifest(directory)
    images = manifest.get("images", {})
    body, pixels = B.read_bundle(folder)
    made = body["made"]
    theirs = {k: str(made["environment"].get(k, "")) for k in ("renderer", "gl_version", "mesa_version",
                                                               "cpu_vendor", "cpu_model")}
    refs = manifest.get("drift", {}).get("environment") or next(iter(images.values()), {})
    same_stack = all(theirs[k] == str(refs.get(k, "")) for k in STACK)
    if not pixels:
        raise UsageError(f"the bundle in {folder} holds no pictures")
    if not same_stack and not portable:
        raise UsageError(f"the bundle was rendered with {theirs['renderer']}, Mesa {theirs['mesa_version']}; the "
                         f"references with {refs.get('renderer')}, Mesa {refs.get('mesa_version')}: exact references "
                         "take pictures from their own stack (--portable judges them by the portable thresholds)")
    requests = {r["name"]: r for r in reference_requests()}
    for name in sorted(pixels):
        if name not in images or name not in requests:
            raise UsageError(f"the bundle's {name} is not a reference of {directory}")
        plain_name(images[name]["file"], "reference_images/manifest.json: file")
        ref = directory / images[name]["file"]
        have = B.sha256(ref.read_bytes()) if ref.is_file() else ""
        if have != body["images"][name]["reference_sha256"]:
            raise UsageError(f"reference {name} changed since the bundle's run compared with it: make a new bundle")
        if not same_stack:
            ours = C.compare_bufs(C.buf_from_array(render_request(requests[name])), C.buf_from_array(pixels[name]),
                                  C.Thresholds.from_dict(thresholds_of(images[name], PORTABLE)), "render here",
                                  f"bundle {name}", flip=False)
            if not ours.passed:
                raise UsageError(f"the bundle's {name} is not this code's picture by the portable rules: {ours.reason}")
    print(f"bundle from commit {made.get('commit') or '?'} ({made.get('mode')} mode), "
          f"{theirs['renderer']}, Mesa {theirs['mesa_version']}, {theirs['cpu_vendor']}: "
          f"{len(pixels)} pictures checked", file=out)
    for name in sorted(pixels):
        entry = images[name]
        f = body["images"][name]["figures"]
        print(f"{'would take' if dry_run else 'took'} {name}: it failed with {f.get('reason')}", file=out)
        if dry_run:
            continue
        C.write_pixels(directory / entry["file"], pixels[name])
        images[name] = entry | {k: theirs[k] for k in theirs} | {
            "date": made.get("date") or today(),
            "accepted_from": {"commit": made.get("commit", ""), "mode": made.get("mode", ""),
                              "sha256": body["images"][name]["sha256"], "bundle_digest": B.digest(body)}}
    if not dry_run:
        save_manifest(manifest, directory)
    return 0


def file_name(name: str) -> str:
    return f"{name}.png"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="scripts/update-references",
                                description="Rewrite only the references that are missing or fail; say by how much.")
    p.add_argument("names", nargs="*", metavar="NAME", help="only these references (default: all)")
    p.add_argument("--measure", action="store_true",
                   help="measure the drift again (every source, both modes) and derive the thresholds from it")
    p.add_argument("--dry-run", action="store_true", help="say what would change, write nothing")
    p.add_argument("--failing", action="store_true",
                   help="rewrite only the references whose image test fails (this run's mode, the manifest's "
                        "thresholds), printing each one's difference first; add nothing, measure nothing")
    p.add_argument("--from", dest="bundle", metavar="DIR",
                   help="apply the candidate bundle a failing image run left in DIR (test-output/candidates), "
                        "after checking each picture's SHA-256 and that it was rendered on the references' stack")
    p.add_argument("--portable", action="store_true",
                   help="with --from: take a bundle from another stack, each picture judged by the portable "
                        "thresholds against a render of its request here")
    p.add_argument("--mesa", action="store_true",
                   help="only say which Mesa renders here, whether the references were made with it, "
                        "and so which mode the image tests use")
    args = p.parse_args(argv)
    try:
        if args.mesa:
            print(mesa_report())
            return 0
        if args.portable and not args.bundle:
            raise UsageError("--portable goes with --from DIR")
        if args.bundle:
            if args.measure or args.failing or args.names:
                raise UsageError("--from applies a bundle as it is: no --measure, --failing or NAME")
            return apply_bundle(args.bundle, args.portable, args.dry_run)
        if args.failing:
            if args.measure:
                raise UsageError("--failing keeps the measured thresholds: it cannot be combined with --measure")
            return update_failing(args.names, args.dry_run)
        return update(args.names, args.measure, args.dry_run)
    except UsageError as e:
        print(f"update-references: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
