// WebGL2: programs, buffers, one draw per Draw

// the programs a frame of this page draws (buildFrame); the others of shaders.PROGRAMS (a debug
// switch of the atlas) are compiled and reported, but a failure there keeps no picture from showing
const DRAWN = new Set(["gouraud", "phong", "flat", "unlit", "shadow"]);

const Renderer = {
  create(canvas) {
    // no antialiasing (one sample, as the references), the buffer kept for reading back, and no
    // alpha: the shadow's alpha 0.9 must not blend the canvas with the page
    const gl = canvas.getContext("webgl2", {antialias: false, preserveDrawingBuffer: true, alpha: false, depth: true,
                                            stencil: false, premultipliedAlpha: false, powerPreference: "default"});
    if (!gl) throw new Error("this browser gives no WebGL2 context");
    this.gl = gl;
    this.programs = {};
    this.buffers = new Map();
    this.targets = {};
    return this;
  },

  compile(profile, overrides) {   // every program of shaders.PROGRAMS, or the first error
    const gl = this.gl, built = {}, results = [];
    for (const [name, [vertName, fragName]] of Object.entries(DATA.programs)) {
      const r = {program: name, profile, ok: false, log: ""};
      results.push(r);
      let vert, frag;
      try {
        vert = assemble(vertName, "vertex", "es300", profile, overrides);
        frag = assemble(fragName, "fragment", "es300", profile, overrides);
      } catch (e) { r.log = String(e.message); continue; }
      const prog = gl.createProgram(), logs = [];
      for (const [type, sh] of [[gl.VERTEX_SHADER, vert], [gl.FRAGMENT_SHADER, frag]]) {
        const s = gl.createShader(type);
        gl.shaderSource(s, sh.text);
        gl.compileShader(s);
        if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
          logs.push((type === gl.VERTEX_SHADER ? "vertex: " : "fragment: ") + mapLog(gl.getShaderInfoLog(s), sh).trim());
        gl.attachShader(prog, s);
        gl.deleteShader(s);
      }
      if (logs.length) { r.log = logs.join("\n"); gl.deleteProgram(prog); continue; }
      gl.bindAttribLocation(prog, 0, "in_P");
      gl.bindAttribLocation(prog, 1, "in_N");
      gl.linkProgram(prog);
      if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) {
        r.log = "link: " + gl.getProgramInfoLog(prog).trim();
        gl.deleteProgram(prog);
        continue;
      }
      const uniforms = {};
      for (let i = 0; i < gl.getProgramParameter(prog, gl.ACTIVE_UNIFORMS); i++) {
        const u = gl.getActiveUniform(prog, i);
        uniforms[u.name] = {type: u.type, loc: gl.getUniformLocation(prog, u.name)};
      }
      r.ok = true;
      built[name] = {prog, uniforms, vert, frag};
    }
    return {built, results, ok: results.every(r => r.ok || !DRAWN.has(r.program))};
  },

  use(built) {
    for (const p of Object.values(this.programs)) this.gl.deleteProgram(p.prog);
    this.programs = built;
  },

  meshBuffers(mesh) {
    const gl = this.gl;
    if (!this.buffers.has(mesh)) {
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      const attrib = (loc, data) => {
        const b = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, b);
        gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
        gl.enableVertexAttribArray(loc);
        gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0);
      };
      attrib(0, mesh.positions);
      if (mesh.normals) attrib(1, mesh.normals); else gl.disableVertexAttribArray(1);
      const ibo = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, mesh.indices, gl.STATIC_DRAW);
      gl.bindVertexArray(null);
      this.buffers.set(mesh, {vao, count: mesh.indices.length});
    }
    return this.buffers.get(mesh);
  },

  setUniform(u, v) {
    const gl = this.gl;
    switch (u.type) {
      case gl.BOOL: case gl.INT: gl.uniform1i(u.loc, Number(v)); break;
      case gl.FLOAT: gl.uniform1f(u.loc, v); break;
      case gl.FLOAT_VEC3: gl.uniform3fv(u.loc, Float32Array.from(v)); break;
      case gl.FLOAT_VEC4: gl.uniform4fv(u.loc, Float32Array.from(v)); break;
      case gl.FLOAT_MAT3: gl.uniformMatrix3fv(u.loc, false, M.columns(v, 3)); break;
      case gl.FLOAT_MAT4: gl.uniformMatrix4fv(u.loc, false, M.columns(v, 4)); break;
      default: throw new Error("uniform of an unexpected type " + u.type);
    }
  },

  target(w, h) {   // an RGBA8 colour texture and a 24-bit depth buffer, for the views
    const gl = this.gl, key = w + "x" + h;
    if (!this.targets[key]) {
      const fbo = gl.createFramebuffer(), tex = gl.createTexture(), depth = gl.createRenderbuffer();
      gl.bindTexture(gl.TEXTURE_2D, tex);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, w, h);
      gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, w, h);
      gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
      this.targets[key] = fbo;
    }
    return this.targets[key];
  },

  render(frame, profile, fbo = null) {   // every piece of state the picture depends on, every time
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.viewport(0, 0, frame.width, frame.height);
    gl.enable(gl.DEPTH_TEST); gl.depthFunc(gl.LEQUAL); gl.depthMask(true);
    gl.disable(gl.BLEND); gl.disable(gl.CULL_FACE); gl.disable(gl.SCISSOR_TEST); gl.disable(gl.DITHER);
    gl.frontFace(gl.CCW); gl.lineWidth(1);
    gl.clearColor(...frame.clear); gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    for (const draw of frame.draws) {
      const p = this.programs[draw.program];
      gl.useProgram(p.prog);
      for (const [name, value] of Object.entries(uniformValues(frame, draw, profile)))
        if (name in p.uniforms) this.setUniform(p.uniforms[name], value);
      const b = this.meshBuffers(draw.mesh);
      gl.bindVertexArray(b.vao);
      gl.drawElements(draw.mesh.primitive === "lines" ? gl.LINES : gl.TRIANGLES, b.count, gl.UNSIGNED_INT, 0);
    }
    gl.bindVertexArray(null);
  },

  read(frame) {    // the bound framebuffer's pixels, top row first
    const gl = this.gl, w = frame.width, h = frame.height, px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const out = new Uint8ClampedArray(w * h * 4);
    for (let y = 0; y < h; y++) out.set(px.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
    return out;
  },
};
