"""Candidate bundles as untrusted input (shadelab.qa.bundle.read_bundle): a bundle written by
write_bundle reads back picture for picture; every way of editing or forging one is refused with
one line saying why; --portable takes another stack's picture only where it is this code's.
(The bundle of a real failing image run, applied end to end: test_images.py.)"""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from shadelab.errors import UsageError
from shadelab.qa import bundle, update
from shadelab.qa import compare as C
from shadelab.qa import manifest as MF
from shadelab.qa import references as REF

from helpers import invert_block


@pytest.fixture
def made(tmp_path):
    ref = tmp_path / "ref.png"
    ref.write_bytes(b"old reference")
    px = np.arange(6 * 5 * 3, dtype=np.uint8).reshape(6, 5, 3)
    folder = tmp_path / "bundle"
    info = {"commit": "abc", "mode": "exact", "mode_why": "w", "date": "d",
            "environment": {"renderer": "llvmpipe", "mesa_version": "22.3.6"}}
    bundle.write_bundle(folder, {"sphere-gouraud": (px, ref, {"maxerror": 0.5, "nfail": 3}, "shadelab render")}, info)
    return folder, px


def _edit(folder, edit, resign=True):
    body = json.loads((folder / bundle.BUNDLE).read_text())
    body.pop("digest")
    edit(body)
    (folder / bundle.BUNDLE).write_text(json.dumps(body | ({"digest": bundle.digest(body)} if resign else {})))


def refused(folder) -> str:
    with pytest.raises(UsageError) as e:
        bundle.read_bundle(folder)
    assert "\n" not in str(e.value)
    return str(e.value)


def test_a_bundle_reads_back_as_it_was_written(made):
    folder, px = made
    body, pixels = bundle.read_bundle(folder)
    assert np.array_equal(pixels["sphere-gouraud"], px)
    e = body["images"]["sphere-gouraud"]
    assert e["size"] == [5, 6] and e["reference_sha256"] == bundle.sha256(b"old reference")
    assert e["figures"]["nfail"] == 3 and body["made"]["commit"] == "abc"


def test_an_edited_manifest_or_picture_is_refused(made):
    folder, _ = made
    _edit(folder, lambda b: b["made"].update(commit="other"), resign=False)
    assert "was edited after the bundle was made: its digest does not match" in refused(folder)


def test_an_edited_picture_is_refused(made):
    folder, _ = made
    data = bytearray((folder / "sphere-gouraud.png").read_bytes())
    data[-20] ^= 1
    (folder / "sphere-gouraud.png").write_bytes(bytes(data))
    assert "sphere-gouraud.png was edited after the bundle was made" in refused(folder)


@pytest.mark.parametrize("name,why", [("../x", "is not a plain name"), ("a/b", "is not a plain name"),
                                      (".hidden", "is not a plain name")])
def test_a_name_that_is_not_plain_is_refused(made, name, why):
    folder, _ = made
    _edit(folder, lambda b: b["images"].update({name: dict(b["images"]["sphere-gouraud"], file=f"{name}.png")}))
    assert why in refused(folder)


def test_a_picture_under_another_file_name_is_refused(made):
    folder, _ = made
    _edit(folder, lambda b: b["images"]["sphere-gouraud"].update(file="manifest.json"))
    assert "its file must be sphere-gouraud.png" in refused(folder)


def test_a_linked_or_missing_picture_and_a_bad_manifest_are_refused(made, tmp_path):
    folder, _ = made
    target = tmp_path / "elsewhere.png"
    os.replace(folder / "sphere-gouraud.png", target)
    (folder / "sphere-gouraud.png").symlink_to(target)
    assert "is not a regular file" in refused(folder)
    (folder / "sphere-gouraud.png").unlink()
    assert "is not a regular file" in refused(folder)
    (folder / bundle.BUNDLE).write_text("{")
    assert "is not JSON" in refused(folder)
    (folder / bundle.BUNDLE).write_text(json.dumps({"format": "other"}))
    assert "is not a 'shadelab reference bundle 1' manifest" in refused(folder)
    (folder / bundle.BUNDLE).write_bytes(b" " * (bundle.MAX_JSON + 1))
    assert "is larger than" in refused(folder)
    assert "is not a bundle folder" in refused(tmp_path / "none")


@pytest.mark.slow
def test_a_bundle_from_another_stack_is_taken_with_portable_only_where_it_is_this_codes_picture(tmp_path, monkeypatch,
                                                                                                capsys):
    """A bundle that says it was rendered on another Mesa: refused without --portable; with it, a
    picture that passes the portable thresholds against a render here is taken, a broken one
    refused, nothing written."""
    refs = tmp_path / "reference_images"
    shutil.copytree(MF.reference_dir(), refs)
    monkeypatch.setenv("SHADELAB_REFERENCE_DIR", str(refs))
    manifest = MF.load_manifest(refs)
    name = "sphere-gouraud"
    entry = manifest["images"][name]
    req = {r["name"]: r for r in REF.reference_requests()}[name]
    here = REF.render_request(req)
    made = {"commit": "c", "mode": "portable", "mode_why": "w", "date": "d",
            "environment": {"renderer": "softpipe", "mesa_version": "99.0.0"}}

    def run(folder, *args) -> tuple[int, str]:
        rc = update.main(["--from", str(folder), *args])
        return rc, capsys.readouterr().err

    good = tmp_path / "good"
    bundle.write_bundle(good, {name: (here, refs / entry["file"], {}, entry["command"])}, made)
    before = (refs / entry["file"]).read_bytes()
    rc, err = run(good)
    assert rc == 2 and "the bundle was rendered with softpipe, Mesa 99.0.0" in err and len(err.splitlines()) == 1
    broken = tmp_path / "broken.png"
    C.write_pixels(broken, here)
    invert_block(broken)
    bad = tmp_path / "bad"
    bundle.write_bundle(bad, {name: (bundle.read_rgb8(broken), refs / entry["file"], {}, entry["command"])}, made)
    rc, err = run(bad, "--portable")
    assert rc == 2 and f"the bundle's {name} is not this code's picture by the portable rules" in err, err
    assert (refs / entry["file"]).read_bytes() == before
    rc, err = run(good, "--portable")
    assert rc == 0, err
    taken = MF.load_manifest(refs)["images"][name]
    assert taken["mesa_version"] == "99.0.0" and taken["accepted_from"]["mode"] == "portable"
    assert np.array_equal(bundle.read_rgb8(refs / entry["file"]), here)
