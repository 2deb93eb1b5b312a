"""The bench headline's figures beside its side-by-side ratios (shadelab.bench.headline):
--tessellation auto is set against the chapter's 50x50 of the same scene, size and shading only.
Judged on rows made by hand, so each figure has one right value."""

from __future__ import annotations

from shadelab.bench import headline as HL


def row(size, tess, within2, ms, triangles, slices=50, shading="gouraud"):
    return {"backend": "gl", "scene": "sphere", "width": size, "height": size, "shading": shading,
            "tessellation": tess, "within2": within2, "ms_median": ms, "triangles": triangles, "slices": slices,
            "stacks": slices, "err_mean": 0.1}


def test_auto_is_set_against_the_50x50_of_its_own_size_and_shading():
    rows = [row(512, "auto", 0.95, 2.0, 9000, slices=70), row(512, "50", 0.95, 1.0, 5000),
            row(256, "auto", 0.90, 1.5, 4000, slices=40), row(1024, "50", 0.99, 3.0, 5000),
            row(512, "auto", 0.80, 2.5, 9000, slices=70, shading="phong"), row(512, "50", 0.81, 1.2, 5000,
                                                                                shading="phong")]
    pairs = {(a["size"], a["shading"]): a for a in HL.auto_against_chapter(rows)}
    assert set(pairs) == {(512, "gouraud"), (512, "phong")}              # 256 has no 50x50 of its own
    g = pairs[(512, "gouraud")]
    assert (g["auto"], g["triangles_auto"], g["triangles_50"], g["ms_auto"], g["ms_50"]) == ("70x70", 9000, 5000,
                                                                                           2.0, 1.0)
