"""glslangValidator (Khronos' reference front end) on the GLSL ES 3.00 text of a check's stages.

WebGL2 and the playground run GLSL ES 3.00, which refuses code desktop GLSL 3.30 takes (an int
where a float is wanted): the check compiles the student's chunk both ways. The stages are written
to files this module names (0.vert, 1.frag, ...) in a private folder: the student's path and text
never reach the command line.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from shadelab import shaders
from shadelab.errors import UsageError


class ES300Validation:
    """glslangValidator (Khronos' reference front end) on the GLSL ES 3.00 text of each stage, in
    one run, started at once and read by `errors()`: it runs while Mesa compiles."""

    def __init__(self, stages: list[tuple[str, str, shaders.Shader]]):
        exe = shutil.which("glslangValidator")
        if not exe:
            raise UsageError("glslangValidator is missing: apt-get install glslang-tools")
        self.named, seen = {}, set()
        for label, stage, sh in stages:
            if sh.text not in seen:
                seen.add(sh.text)
                self.named[f"{len(self.named)}.{'vert' if stage == 'vertex' else 'frag'}"] = (label, sh)
        self.tmp = tempfile.TemporaryDirectory(prefix="shadelab-es300-")
        for fname, (_, sh) in self.named.items():
            Path(self.tmp.name, fname).write_text(sh.text)
        self.proc = subprocess.Popen([exe, *self.named], cwd=self.tmp.name, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True) if self.named else None

    def errors(self) -> list[str]:
        """The error lines, in the student's file and line (empty when every stage compiles)."""
        if self.proc is None:
            return []
        log, _ = self.proc.communicate()
        self.tmp.cleanup()
        if self.proc.returncode == 0:
            return []
        errors, current = [], None
        for line in log.splitlines():
            if line.strip() in self.named:
                current = self.named[line.strip()]
            elif current and line.startswith("ERROR: ") and "compilation terminated" not in line \
                    and "compilation errors" not in line and "No code generated" not in line:
                text = shaders.map_log(line[len("ERROR: "):].strip(), current[1])
                if text not in errors:
                    errors.append(text)
        return errors or [" ".join(log.split())[:300]]
