"""The bench's mesh rows (`shadelab bench --meshes`).

1. Where the weightings differ (the atlas entry mesh-creases): for each sample mesh, the
   chapter's unweighted average (5.3), the angle and area weightings and each of them split at
   a crease, against the mesh's true face shading (shadelab.meshes.crease_figures): how far the
   Lambert term max(N.L, 0) of the Gouraud-interpolated vertex normals is from the face's own.
2. Speed: a 100,000-triangle mesh (a torus of quads) at 512x512: the time to load it in a fresh
   process (Python and shadelab, the trimesh import, the file read, the polygons and normals),
   gl and numpy ms/frame measured frame for frame in alternation in one process, and where each
   frame goes: numpy's geometry stages (vertex lighting, clipping, setup) against its raster
   stages, gl against an empty frame (clear and read back) and against the 12-triangle cube.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from shadelab import meshes

CREASE_MESHES = ("cube", "cylinder", "prism", "uvsphere", "torus", "octahedron")
CREASE_COLUMNS = ("mesh", "label", "rule", "crease", "vertices", "mean_dNL", "max_dNL", "share_over_2_255",
                  "max_normal_angle_deg")


def crease_rows(names: tuple[str, ...] = CREASE_MESHES, crease: float = 30.0,
                light: tuple = (5.0, 5.0, 5.0)) -> list[dict]:
    """One row per sample mesh and rule (chapter, angle, area, each also split at `crease`)."""
    rows = []
    for name in names:
        polys = meshes.read(meshes.resolve(f"{meshes.SAMPLE_PREFIX}{name}"))
        for label, r in meshes.crease_figures(polys, light=light, crease=crease).items():
            rows.append({"mesh": name, "label": label, "rule": r["rule"],
                         "crease": "" if r["crease"] is None else r["crease"],
                         **{k: r[k] for k in CREASE_COLUMNS[4:]}})
    return rows


def big_torus(triangles: int = 100_000) -> str:
    """A torus of quads with about `triangles` triangles, as OBJ text."""
    minor = 200
    major = max(3, round(triangles / (2 * minor)))
    return meshes.obj_text(*meshes.torus(major=major, minor=minor))


LOAD_PROBE = r"""
import json, sys, time
t0 = time.perf_counter()
from shadelab import meshes
from shadelab.meshes import reader
t1 = time.perf_counter()
import trimesh
t2 = time.perf_counter()
parts = reader._trimesh_parts(meshes.check_path(sys.argv[1]))
t3 = time.perf_counter()
polys = meshes.read(sys.argv[1])
t4 = time.perf_counter()
mesh, _ = meshes.vertex_normals(polys, "chapter")
t5 = time.perf_counter()
print(json.dumps({"shadelab_import_s": t1 - t0, "trimesh_import_s": t2 - t1, "trimesh_read_s": t3 - t2,
                  "read_and_polygons_s": t4 - t3, "chapter_normals_s": t5 - t4,
                  "triangles": int(len(polys.triangles)), "polygons": int(polys.polygon_count),
                  "vertices": int(len(mesh.positions))}))
"""


def _median_ms(fn, frames: int) -> float:
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(times)


def speed_rows(triangles: int = 100_000, size: int = 512, frames: int = 10) -> dict:
    """The 100k-triangle figures (module docstring), measured side by side in this process."""
    from shadelab import rasterizer
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides

    out: dict = {"size": size, "frames": frames}
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "torus100k.obj"
        path.write_text(big_torus(triangles))
        out["file_bytes"] = path.stat().st_size
        wall = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", LOAD_PROBE, str(path)], capture_output=True, text=True,
                           timeout=600)
        out["load_process_wall_s"] = time.perf_counter() - wall
        if r.returncode != 0:
            raise RuntimeError(r.stderr)
        out.update(json.loads(r.stdout))
        big = with_overrides(load_scene(str(path)), width=size, height=size, angle=30.0)
        cube = with_overrides(load_scene("sample:cube"), width=size, height=size, angle=30.0)
        t0 = time.perf_counter()
        frame = build_frame(big)
        out["build_frame_s"] = time.perf_counter() - t0
        little = build_frame(with_overrides(big, width=128, height=128))   # the same triangles, 1/16 the pixels
    small = build_frame(cube)
    empty = build_frame(with_overrides(cube, axes=False, marker=False))
    empty = type(empty)(**{**empty.__dict__, "draws": ()})
    gl, numpy_backend = get_backend("gl"), get_backend("numpy")
    t0 = time.perf_counter()
    gl.render(frame)
    out["gl_first_frame_ms"] = (time.perf_counter() - t0) * 1000     # programs, buffers uploaded
    numpy_backend.render(frame)
    gl_ms, np_ms = [], []
    for _ in range(frames):                     # frame for frame in alternation
        gl_ms.append(_median_ms(lambda: gl.render(frame), 1))
        np_ms.append(_median_ms(lambda: numpy_backend.render(frame), 1))
    out["gl_ms"] = statistics.median(gl_ms)
    out["numpy_ms"] = statistics.median(np_ms)
    out["gl_cube_ms"] = _median_ms(lambda: gl.render(small), frames)
    gl.render(little)
    out["gl_128_ms"] = _median_ms(lambda: gl.render(little), frames)
    out["gl_empty_ms"] = _median_ms(lambda: gl.render(empty), frames)
    out["numpy_geometry_ms"] = _median_ms(lambda: [rasterizer.geometry_stages(frame, d) for d in frame.draws],
                                          max(3, frames // 2))
    out["numpy_raster_ms"] = out["numpy_ms"] - out["numpy_geometry_ms"]
    numpy_backend.render(little)
    out["numpy_128_ms"] = _median_ms(lambda: numpy_backend.render(little), max(3, frames // 2))
    out["numpy_cube_ms"] = _median_ms(lambda: numpy_backend.render(small), frames)
    return out


def speed_lines(s: dict) -> list[str]:
    """The figures in words, with what dominates each as the numbers say it."""
    ours = s["read_and_polygons_s"] - s["trimesh_read_s"]
    load = s["trimesh_import_s"] + s["read_and_polygons_s"] + s["chapter_normals_s"]
    parts = {"the trimesh import": s["trimesh_import_s"], "trimesh's read": s["trimesh_read_s"],
             "welding, facets and draw order": ours, "the chapter's normals": s["chapter_normals_s"]}
    top = max(parts, key=parts.get)
    kept = s["gl_128_ms"] / s["gl_ms"]
    return [
        f"{s['triangles']} triangles ({s['polygons']} polygons, {s['vertices']} vertices drawn), "
        f"{s['size']}x{s['size']}",
        f"load {load:.2f} s in a fresh process: trimesh import {s['trimesh_import_s']:.2f} s, trimesh's read "
        f"{s['trimesh_read_s']:.2f} s, welding + facets + draw order {ours:.2f} s, chapter normals "
        f"{s['chapter_normals_s']:.2f} s; {top} dominates ({parts[top] / load:.0%}); the whole process, "
        f"Python included, {s['load_process_wall_s']:.2f} s",
        f"gl {s['gl_ms']:.1f} ms/frame (first frame {s['gl_first_frame_ms']:.0f} ms; the cube {s['gl_cube_ms']:.1f}, "
        f"an empty frame {s['gl_empty_ms']:.1f}); at 128x128 the same mesh takes {s['gl_128_ms']:.1f} ms, "
        f"{kept:.0%} of it: {'per-triangle work' if kept > 0.5 else 'filling pixels'} dominates",
        f"numpy {s['numpy_ms']:.0f} ms/frame: geometry stages (vertex lighting, clipping, setup) "
        f"{s['numpy_geometry_ms']:.0f} ms, raster and shading {s['numpy_raster_ms']:.0f} ms; at 128x128 "
        f"{s['numpy_128_ms']:.0f} ms (the cube {s['numpy_cube_ms']:.0f}); numpy/gl {s['numpy_ms'] / s['gl_ms']:.0f}x",
    ]
