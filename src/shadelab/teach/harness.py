"""A student's GLSL function run for real on its sampled inputs, on the GPU.

The exercise's function is compiled into a tiny vertex shader (glsl/harness/NAME.vert, the
student's chunk spliced in place of glsl/chunks/NAME.glsl) that writes its result for every sample
to a buffer by transform feedback, on the same llvmpipe context as the check's renders (the
playground runs the same harness in WebGL2, shadelab.teach.lessons).
"""

from __future__ import annotations

import numpy as np

from shadelab import shaders
from shadelab.teach.samples import Samples


def harness_program(ctx, name: str, overrides: dict):
    """glsl/harness/NAME.vert with the student's chunk, compiled and linked on `ctx` (GLSL 3.30),
    its `result` captured by transform feedback; a ShaderError in the student's line numbers."""
    import moderngl

    vert = shaders.assemble(f"harness/{name}.vert", "vertex", "330", "plain", overrides)
    with ctx:
        try:
            return ctx.program(vertex_shader=vert.text, varyings=["result"])
        except moderngl.Error as e:   # one line, as backends.gl's program() words a program's log
            log = shaders.map_program_log(str(e), vert, vert).splitlines()
            lines = [x.strip() for x in log if x.strip() and not set(x.strip()) <= {"="}
                     and x.strip() not in ("GLSL Compiler failed", "GLSL Linker failed", "vertex_shader")]
            raise shaders.ShaderError("the sample harness does not build: " + "; ".join(lines)) from None


def run_harness(ctx, name: str, overrides: dict, samples: Samples, components: int) -> np.ndarray:
    """(S, components) float32: glsl/harness/NAME.vert at every sample, by transform feedback."""
    import moderngl

    from shadelab.backends.gl import set_uniform

    count = len(samples.category)
    out = np.empty((count, components), np.float32)
    prog = harness_program(ctx, name, overrides)
    with ctx:
        fbo = ctx.simple_framebuffer((1, 1))          # transform feedback needs a framebuffer bound
        fbo.use()
        buffers = {k: ctx.buffer(np.ascontiguousarray(v, np.float32)) for k, v in samples.inputs.items()}
        content = [(buf, f"{samples.inputs[k].shape[1]}f", f"sample_{k}") for k, buf in buffers.items()]
        vao = ctx.vertex_array(prog, content, skip_errors=True)
        groups = [(None, np.arange(count))] if samples.batch is None else \
            [(b, np.flatnonzero(samples.batch == i)) for i, b in enumerate(samples.batches)]
        result = ctx.buffer(reserve=count * components * 4)
        for uniforms, idx in groups:
            for k, v in (uniforms or {}).items():
                if k in prog:
                    set_uniform(prog[k], v)
            vao.transform(result, moderngl.POINTS, vertices=len(idx), first=int(idx[0]))
            got = np.frombuffer(result.read(size=len(idx) * components * 4), np.float32)
            out[idx] = got.reshape(-1, components)
        for x in (vao, result, fbo, prog, *buffers.values()):
            x.release()
    return out
