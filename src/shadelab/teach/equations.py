"""The chapter's equations, and the lines that compute them, found by their tags.

A line that implements an equation carries a tag, `// @eq 5.1.1` in GLSL, `# @eq 5.1.1` in Python,
on the GLSL side (glsl/), the NumPy side (lighting.py, the rasterizer) and the fixed-function GL
side (the legacy backend's GL calls). `shadelab explain` (shadelab.teach.explain) prints them and
the docs site (shadelab.teach.site) shows them; tests/test_teach_explain.py fails when an equation
lacks a line on a side (fixed-function GL has no Phong model and no per-fragment lighting: those
two equations say why instead, and the test holds them to it).
"""

from __future__ import annotations

import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

from shadelab import shaders
from shadelab.teach.mathml import mathml

SRC = Path(__file__).resolve().parent.parent
TAG = re.compile(r"(?://|#)\s*@eq\s+((?:\d+(?:\.\d+)*(?:\.[A-Z])?(?:\s+|$))+)")
SIDES = ("GLSL", "NumPy", "GL")


@dataclass(frozen=True)
class Equation:
    id: str            # what a tag names: 5.1.1, 5.2.H, ...
    title: str
    text: str          # the formula in plain text, as the code computes it
    tex: str           # the same in the TeX subset of shadelab.teach.mathml
    gl_none: str = ""  # why fixed-function GL has no call for it (empty: it has one)

    @property
    def mathml(self) -> str:
        return mathml(self.tex)


LAMBERT = r"I_i K_d \max(N \cdot L, 0)"
EQUATIONS = (
    Equation("5.1.1", "Diffuse reflection (Lambert's law)",
             "Id = Ii Kd max(N.L, 0), N and L unit vectors (no light from behind)",
             r"I_d = " + LAMBERT),
    Equation("5.1.2", "Ambient light", "I = Ia Ka + Ii Kd max(N.L, 0)",
             r"I = I_a K_a + " + LAMBERT),
    Equation("5.1.3", "Distance factor", "I = Ia Ka + Ii Kd max(N.L, 0) / d,  "
             "1 / d = 1 / (kc + kl dist + kq dist^2) (OpenGL's attenuation)",
             r"I = I_a K_a + \frac{" + LAMBERT + r"}{d}, \quad \frac{1}{d} = "
             r"\frac{1}{k_c + k_l \, \text{dist} + k_q \, \text{dist}^2}"),
    Equation("5.2.R", "Specular reflection, Phong's (R.V)^n",
             "I = Ia Ka + [Ii Kd max(N.L, 0) + Is Ks (R.V)^n] / d,  R = 2 (N.L) N - L "
             "(the highlight is 0 where N.L <= 0)",
             r"I = I_a K_a + \frac{" + LAMBERT + r" + I_s K_s (R \cdot V)^n}{d}, \quad R = 2 (N \cdot L) N - L",
             gl_none="fixed-function GL has only Blinn's half vector (OpenGL 2.1, section 2.14.1): the legacy "
                     "backend refuses --specular-model phong"),
    Equation("5.2.H", "Specular reflection, Blinn's half vector (N.H)^n",
             "I = Ia Ka + [Ii Kd max(N.L, 0) + Is Ks (N.H)^n] / d,  H = (L + V) / |L + V| "
             "(the highlight is 0 where N.L <= 0)",
             r"I = I_a K_a + \frac{" + LAMBERT + r" + I_s K_s (N \cdot H)^n}{d}, \quad H = \frac{L + V}{|L + V|}"),
    Equation("5.3", "Gouraud shading", "light each vertex (N_v = sum N_k / |sum N_k|), then interpolate: "
             "Ia = t I1 + (1 - t) I2 along the edges, Is between them along the scanline",
             r"I_a = t I_1 + (1 - t) I_2, \quad I_s = \frac{I_a (x_b - x_s) + I_b (x_s - x_a)}{x_b - x_a}"),
    Equation("5.4", "Phong shading", "interpolate the vertex normals (Na, Nb along the edges, Ns along the "
             "scanline), make Ns unit again, and apply the lighting model at every point",
             r"N_s = \frac{N_a (x_b - x_s) + N_b (x_s - x_a)}{x_b - x_a}, \quad I = I(N_s / |N_s|)",
             gl_none="fixed-function GL lights vertices only; lighting each fragment needs a shader "
                     "(the legacy backend refuses --shading phong)"),
)


# ------------------------------------------------------------------ the tags

@dataclass(frozen=True)
class Line:
    side: str       # GLSL | NumPy | GL
    file: str       # relative to the repository (glsl/...) or to src/shadelab (lighting.py, ...)
    line: int
    code: str       # the statement, its tag and comment removed

    @property
    def student(self) -> bool:
        """A line a student reads first: the plain profile's chunks, lighting.py, the GL calls, and
        the rasterizer's lighting step (a line that lights: light0_color, or the normal made unit);
        not the exact profile's Mesa-order lines, not the rasterizer's interpolation arithmetic."""
        if self.file.startswith("rasterizer/"):
            return "light0_color(" in self.code or "normalize(" in self.code
        return not self.file.startswith("glsl/exact/")

    @property
    def kind(self) -> str:
        if self.file.startswith("glsl/exact/"):
            return "the exact profile (Mesa's order)"
        if not self.student:
            return "the rasterizer's interpolation"
        return ""


def source_files() -> dict[str, list[tuple[str, Path]]]:
    """Where each side's tags are looked for."""
    glsl = shaders.glsl_dir()
    glsl_files = sorted(p for p in glsl.rglob("*") if p.suffix in (".glsl", ".vert", ".frag"))
    numpy_files = [SRC / "maths" / "lighting.py", *sorted((SRC / "rasterizer").glob("*.py"))]
    return {
        "GLSL": [(f"glsl/{p.relative_to(glsl).as_posix()}", p) for p in glsl_files],
        "NumPy": [(p.relative_to(SRC).as_posix(), p) for p in numpy_files],
        "GL": [("backends/legacy.py", SRC / "backends" / "legacy.py")],
    }


def _strip_comment(code: str, side: str) -> str:
    marker = "//" if side == "GLSL" else "#"
    return code.split(marker, 1)[0].rstrip() if marker in code else code.rstrip()


def _statement(lines: list[str], k: int, side: str) -> str:
    """The tagged line and its continuation lines (an open bracket, a GLSL line with no ';')."""
    out = [_strip_comment(lines[k], side)]
    j = k
    while j + 1 < len(lines) and len(out) < 4:
        text = "\n".join(out)
        if side == "GLSL":
            if text.rstrip().endswith((";", "{", "}")) or not text.strip():
                break
        elif sum(text.count(a) - text.count(b) for a, b in ("()", "[]", "{}")) <= 0:
            break
        j += 1
        out.append(_strip_comment(lines[j], side))
    return textwrap.dedent("\n".join(out))


def scan() -> dict[str, dict[str, list[Line]]]:
    """{equation id: {side: [Line, ...]}} over every tag found (unknown ids too)."""
    found: dict[str, dict[str, list[Line]]] = {}
    for side, files in source_files().items():
        for label, path in files:
            lines = path.read_text().splitlines()
            for k, text in enumerate(lines):
                m = TAG.search(text)
                if not m:
                    continue
                for eq in m.group(1).split():
                    found.setdefault(eq, {s: [] for s in SIDES})[side].append(
                        Line(side, label, k + 1, _statement(lines, k, side)))
    return found
