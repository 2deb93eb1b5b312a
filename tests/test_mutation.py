"""The mutation campaign (scripts/mutation, shadelab.bench.mutation): its catalogue is anchored
in today's code, a snippet that is not there exactly once stops it by the mutant's name, two
mutants run end to end against the image tests on a subset of the references, and the
campaign's saved results (docs/mutation) read back into its page. The whole campaign (every
mutant, the rest of the suite, the equivalence check) stays behind the command."""

from __future__ import annotations

import io
import json
import re
import shutil

import pytest

from shadelab.bench import mutation as MU
from shadelab.bench.mutants import HAND, Mutant, catalogue
from shadelab.bench.mutation_copies import MutantError, locate
from shadelab.qa import manifest as MAN

from helpers import ROOT


def test_mutation_catalogue_is_anchored_in_the_code():
    """Every mutant's snippet occurs exactly once in its file (else re-anchor the catalogue), each
    changes its file, the names are unique, and there are at least 30 hand-written mistakes
    besides the generated operator mutants."""
    mutants = catalogue(ROOT)
    assert len(HAND) >= 30 and len(mutants) > len(HAND)
    assert len({m.name for m in mutants}) == len(mutants)
    for m in mutants:
        where = locate(ROOT, m)
        for w, (path, original, replacement) in zip(where, m.edits):
            assert original != replacement, m.name
            lines = (ROOT / path).read_text().splitlines()
            assert original.strip().splitlines()[0] in lines[w["line"] - 1], (m.name, w)


def test_mutation_snippet_not_found_once_names_the_mutant(tmp_path):
    (tmp_path / "a.glsl").write_text("x = max(d, 0.0);\ny = max(d, 0.0);\n")
    twice = Mutant("twice", "?", "glsl", (("a.glsl", "max(d, 0.0)", "d"),))
    gone = Mutant("gone", "?", "glsl", (("a.glsl", "abs(d)", "d"),))
    with pytest.raises(MutantError, match=r"mutant twice: .* occurs 2 times in a.glsl"):
        locate(tmp_path, twice)
    with pytest.raises(MutantError, match=r"mutant gone: .* occurs 0 times in a.glsl"):
        locate(tmp_path, gone)
    assert locate(tmp_path, Mutant("once", "?", "glsl", (("a.glsl", "y = max", "y = min"),))) == \
        [{"path": "a.glsl", "line": 2}]


@pytest.mark.process
def test_mutation_campaign_end_to_end_on_two_mutants(tmp_path):
    """Two mutants through the campaign against two references (sphere-gouraud as the set
    "before", specular-local-viewer added): the local viewer's sign changes no sphere-gouraud
    pixel (an infinite viewer) and is caught by the added reference alone; an unclamped N.L is
    caught by both. Each is killed by its reference's image test, run by pytest in the copy."""
    refs = tmp_path / "refs"
    refs.mkdir()
    keep = ("sphere-gouraud", "specular-local-viewer")
    manifest = MAN.load_manifest()
    for n in keep:
        shutil.copy2(MAN.reference_dir() / f"{n}.png", refs / f"{n}.png")
    (refs / MAN.MANIFEST).write_text(json.dumps(manifest | {"images": {n: manifest["images"][n] for n in keep}}))
    out = tmp_path / "out"
    data = MU.campaign(out, ["exact-local-viewer-sign", "lambert-unclamped"], generate=False, full_suite=False,
                       log=io.StringIO(), reference_dir=refs, before=("sphere-gouraud",))
    rows = {r["name"]: r for r in data["mutants"]}
    viewer, lambert = rows["exact-local-viewer-sign"], rows["lambert-unclamped"]
    for mode in MU.MODES:
        assert viewer["references"][mode] == {"before": False, "after": True, "failing": ["specular-local-viewer"]}
        assert lambert["references"][mode]["before"] and lambert["references"][mode]["after"]
    assert viewer["status"] == lambert["status"] == "killed"
    assert viewer["killed_by"] == "tests/test_images.py::test_image_matches_reference[specular-local-viewer]"
    assert lambert["killed_by"] == "tests/test_images.py::test_image_matches_reference[sphere-gouraud]"
    w = viewer["where"][0]
    assert w["path"] == "glsl/exact/chunks/basic_lighting.glsl"
    assert "normalize(-P)" in (ROOT / w["path"]).read_text().splitlines()[w["line"] - 1]
    s = data["summary"]
    assert s["references_exact_before"]["caught"] == 1 and s["references_exact_after"]["caught"] == 2
    assert json.loads((out / "mutation.json").read_text())["done"] is True
    page = (out / "index.html").read_text()
    assert "exact-local-viewer-sign" in page and "specular-local-viewer" in page


def test_the_saved_campaign_reads_back_into_its_page(tmp_path):
    """`scripts/mutation --page` over docs/mutation/mutation.json (the last full campaign, kept in
    the repository): the page names every mutant with its verdict and the kill rates per mode."""
    saved = json.loads((ROOT / "docs" / "mutation" / "mutation.json").read_text())
    shutil.copy2(ROOT / "docs" / "mutation" / "mutation.json", tmp_path / "mutation.json")
    assert MU.main(["--page", "--out", str(tmp_path)]) == 0
    page = (tmp_path / "index.html").read_text()
    rows = re.findall(r'<tr><td><b>([^<]+)</b></td>.*?<td class="(killed|survived|equivalent)">', page)
    assert rows == [(r["name"], r["status"]) for r in saved["mutants"]] and len(rows) >= 30
    for mode in MU.MODES:
        after = saved["summary"][f"references_{mode}_after"]
        assert re.search(rf"<tr><td>{mode}</td><td>\d+/\d+ \(\d+%\)</td><td>{after['caught']}/{after['of']} ", page)
