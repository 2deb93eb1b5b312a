"""Where the chapter's vertex normals fail: smoothing across hard edges (5.3, first step)."""

from __future__ import annotations

import dataclasses

from shadelab.atlas.common import pictures, render, scene
from shadelab.atlas.modes import Context, Result, mode

RULES = ("chapter", "angle", "area", "chapter+crease30", "angle+crease30", "area+crease30")


@mode("mesh-creases", "Averaged vertex normals smooth across hard edges", "5.3",
      parameter="vertex-normal rule", metric="surface off by more than 2/255 (cylinder with hard rims)",
      unit="% of the area", threshold=0.0, fix="a crease angle (crease = 30): split the vertices at sharp edges",
      lesson="A cylinder with hard rims: averaging the normals of the faces around each vertex (5.3's first step) "
             "rounds the rims off, so the caps and the side blend into each other; splitting the vertices at sharp "
             "edges keeps them hard.",
      formula=r"N_v = \frac{\sum_k N_k}{|\sum_k N_k|}")
def mesh_creases(ctx: Context) -> Result:
    """5.3's first step averages the normals of the polygons sharing a vertex, N_v = sum N_k /
    |sum N_k|, whatever the angle between them: at a cube's corner or a cylinder's rim the average
    points between the faces, and Gouraud shades a hard edge as if it were round. Measured
    (shadelab.meshes.crease_figures): the Lambert term of the interpolated vertex normals against
    each polygon's own, over the surface, for the chapter's unweighted average, trimesh's angle and
    area weightings, and each split at a 30-degree crease. Predicted: 0 for the crease rules on a
    mesh whose every edge is hard (the prism: every face flat); series: the prism and the cube.
    Pictures: the cylinder with face normals (the truth for a faceted solid) against the chapter's."""
    from shadelab import meshes
    figures = {}
    for name in ("cylinder", "prism", "cube"):
        polys = meshes.read(meshes.resolve(f"{meshes.SAMPLE_PREFIX}{name}"))
        rows = meshes.crease_figures(polys, light=(5.0, 5.0, 5.0), crease=30.0)
        figures[name] = [100.0 * rows[r]["share_over_2_255"] for r in RULES]
    predicted = [None, None, None, 0.0, 0.0, 0.0]
    s = scene(f"{meshes.SAMPLE_PREFIX}cylinder", ctx.size, axes=False, marker=False, angle=25.0)
    face = render(dataclasses.replace(s, mesh_normals="face"))
    chapter = render(dataclasses.replace(s, mesh_normals="chapter"))
    creased = render(dataclasses.replace(s, mesh_normals="chapter", mesh_crease=30.0))
    worst = {"value": "area", "cylinder_pct": figures["cylinder"][2], "chapter_pct": figures["cylinder"][0]}
    said = (f"With the chapter's average {figures['cylinder'][0]:.0f}% of the cylinder's surface is off by more than "
            f"2/255 against its faces' own shading; split at 30 degrees, {figures['cylinder'][3]:.0f}% (its side, "
            "which is meant to be smooth). On the prism, whose every edge is hard, the crease leaves none.")
    pics = pictures(face, chapter, creased, names={"truth": "face normals", "method": "the chapter's average",
                                                   "fixed": "split at 30 degrees"})
    return Result(list(RULES), figures["cylinder"], [None] * 6, worst, pics,
                  said=said, scene=dataclasses.replace(s, mesh_normals="chapter"),
                  series={"prism (all edges hard)": figures["prism"], "cube": figures["cube"],
                          "prism predicted": predicted},
                  notes="The cylinder's residual with the crease is its side, which is meant to be smooth; "
                        "the pictures' third column is the chapter's rule split at 30 degrees.")
