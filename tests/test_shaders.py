"""The GLSL in glsl/: every program validates with glslangValidator (Khronos' reference
front end), every file names the chapter section it implements, and the loader splices
each chunk once."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from shadelab import shaders

GLSL = Path(shaders.glsl_dir())


def test_glslang_validator_is_installed():
    assert shutil.which("glslangValidator"), "scripts/setup installs glslang-tools"


@pytest.mark.parametrize("program", sorted(shaders.PROGRAMS))
def test_programs_validate(tmp_path, program):
    vert, frag = shaders.program_sources(program)
    for text, ext in ((vert, "vert"), (frag, "frag")):
        f = tmp_path / f"{program}.{ext}"
        f.write_text(text)
        r = subprocess.run(["glslangValidator", str(f)], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("path", sorted(p.relative_to(GLSL).as_posix() for p in GLSL.rglob("*")
                                        if p.suffix in (".vert", ".frag", ".glsl")))
def test_each_file_cites_what_it_implements(path):
    text = (GLSL / path).read_text()
    assert re.search(r"\b5\.\d(\.\d)?\b|GL_FLAT|shadow matrix|Lighting disabled|OpenGL 2\.1|vertex transform",
                     text), path


def test_chunks_are_spliced_once():
    vert, frag = shaders.program_sources("gouraud")
    assert vert.count("float lambert(") == 1 and "#include" not in vert
    assert vert.count("uniform Light0 light0;") == 1
