// Lessons (?lesson=NAME): an exercise's stub in the editor and the sampled-input check of
// `shadelab exercise check` in the page (DATA.lessons: written out of shadelab.teach.lessons)

const Lessons = {
  init(app, name) {
    const sel = app.$("lesson"), lessons = DATA.lessons || {};
    for (const [key, l] of Object.entries(lessons)) {
      const o = document.createElement("option");
      o.value = key;
      o.textContent = `${l.section} ${key}`;
      o.title = l.formula;
      sel.appendChild(o);
    }
    sel.addEventListener("change", () => {
      const q = new URLSearchParams(location.search);
      if (sel.value) q.set("lesson", sel.value); else q.delete("lesson");
      if (sel.value) for (const k of ["scene", "shading", "specular_model"]) q.delete(k);   // the lesson's own view
      q.delete("code");                       // another lesson opens without this one's edits (link.js)
      location.search = q.toString();
    });
    if (!name) return;
    if (!(name in lessons)) throw new Error(`lesson=${name}: one of ${Object.keys(lessons).join(", ")}`);
    const l = lessons[name];
    sel.value = name;
    app.lesson = {name, chunk: l.chunk, stub: l.stub, data: l};
    let text = null;
    try { text = localStorage.getItem(STORE + "lesson:" + name); } catch (e) { /* storage off */ }
    app.overrides[l.chunk] = text ?? l.stub;
    const q = new URLSearchParams(location.search);
    if (!q.has("scene")) {                    // the first request the checker renders the exercise with
      const keep = {size: app.state.size, profile: app.state.profile, bare: false};
      app.state = Object.assign(State.fromScene(l.opens.scene), keep);
      if (l.opens.shading) app.state.shading = l.opens.shading;
      if (l.opens.specular_model) app.state.specular_model = l.opens.specular_model;
    }
    document.body.classList.add("lesson");
    app.$("lesson-card").hidden = false;
    app.$("lesson-formula").innerHTML = "";
    const head = document.createElement("b"), code = document.createElement("code");
    head.textContent = `${l.section} ${l.summary}`;
    code.textContent = l.formula;
    app.$("lesson-formula").append(head, document.createElement("br"), "write: ", code);
    app.$("lesson-why").textContent = l.why.join("\n");
    app.$("lesson-why").style.whiteSpace = "pre-line";
    app.$("check").addEventListener("click", () => this.show(app, this.check(app)));
    for (const [id, text2] of [["caption-a", "yours"], ["caption-b", "the chapter's"],
                               ["caption-split-a", "yours"], ["caption-split-b", "the chapter's"]])
      app.$(id).textContent = text2;
  },

  // the views: Gouraud | Phong of the request, or in a lesson yours | the chapter's (no edits)
  pair(app) {
    if (!app.lesson) return [["a", "gouraud", null], ["b", "phong", null]];
    if (!this.chapters || this.chaptersProfile !== app.state.profile) {
      if (this.chapters) for (const p of Object.values(this.chapters)) app.renderer.gl.deleteProgram(p.prog);
      this.chapters = app.renderer.compile(app.state.profile, {}).built;
      this.chaptersProfile = app.state.profile;
    }
    return [["a", app.state.shading, null], ["b", app.state.shading, this.chapters]];
  },
  query() { return App.lesson ? "&lesson=" + encodeURIComponent(App.lesson.name) : ""; },
  changed(app) { if (app.lesson) this.show(app, this.check(app)); },

  // the harness (glsl/harness/NAME.vert, the editor's text in place of the chunk) at every sampled
  // input, captured by transform feedback: (S * components) float32, as harness.run_harness
  run(app, l, overrides) {
    const gl = app.renderer.gl, s = l.samples, S = s.category.length, comp = l.components;
    const vert = assemble(l.harness, "vertex", "es300", "plain", overrides);
    const frag = "#version 300 es\nprecision highp float;\nout vec4 c;\nvoid main() { c = vec4(0.0); }\n";
    const prog = gl.createProgram(), logs = [];
    for (const [type, text] of [[gl.VERTEX_SHADER, vert.text], [gl.FRAGMENT_SHADER, frag]]) {
      const sh = gl.createShader(type);
      gl.shaderSource(sh, text);
      gl.compileShader(sh);
      if (!gl.getShaderParameter(sh, gl.COMPILE_STATUS)) logs.push(mapLog(gl.getShaderInfoLog(sh), vert).trim());
      gl.attachShader(prog, sh);
      gl.deleteShader(sh);
    }
    gl.transformFeedbackVaryings(prog, [l.varying], gl.INTERLEAVED_ATTRIBS);   // one varying: a mat4 is 16 floats
    if (!logs.length) gl.linkProgram(prog);
    if (logs.length || !gl.getProgramParameter(prog, gl.LINK_STATUS)) {
      const log = logs.join("\n") || gl.getProgramInfoLog(prog);
      gl.deleteProgram(prog);
      throw new Error(log);
    }
    gl.useProgram(prog);
    const vao = gl.createVertexArray(), made = [];
    gl.bindVertexArray(vao);
    for (const [name, rows] of Object.entries(s.attributes)) {
      const loc = gl.getAttribLocation(prog, name);
      if (loc < 0) continue;                   // an input the function never reads
      const b = gl.createBuffer();
      made.push(b);
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, Float32Array.from(rows.flat()), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, rows[0].length, gl.FLOAT, false, 0, 0);
    }
    const uniforms = {};
    for (let i = 0; i < gl.getProgramParameter(prog, gl.ACTIVE_UNIFORMS); i++) {
      const u = gl.getActiveUniform(prog, i);
      uniforms[u.name] = {type: u.type, loc: gl.getUniformLocation(prog, u.name)};
    }
    const result = gl.createBuffer();
    gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, result);
    gl.bufferData(gl.TRANSFORM_FEEDBACK_BUFFER, S * comp * 4, gl.STATIC_READ);
    gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, null);
    const tf = gl.createTransformFeedback();
    gl.enable(gl.RASTERIZER_DISCARD);
    let first = 0;
    while (first < S) {                        // one run per batch of inputs that share their uniforms
      const batch = s.batch ? s.batch[first] : null;
      let end = first + 1;
      while (end < S && s.batch && s.batch[end] === batch) end++;
      if (batch !== null)
        for (const [k, v] of Object.entries(s.uniforms[batch])) if (k in uniforms) app.renderer.setUniform(uniforms[k], v);
      gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, tf);
      gl.bindBufferRange(gl.TRANSFORM_FEEDBACK_BUFFER, 0, result, first * comp * 4, (end - first) * comp * 4);
      gl.beginTransformFeedback(gl.POINTS);
      gl.drawArrays(gl.POINTS, first, end - first);
      gl.endTransformFeedback();
      gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, null);
      gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, null);
      first = end;
    }
    gl.disable(gl.RASTERIZER_DISCARD);
    const got = new Float32Array(S * comp);
    gl.bindBuffer(gl.COPY_READ_BUFFER, result);
    gl.getBufferSubData(gl.COPY_READ_BUFFER, 0, got);
    gl.bindBuffer(gl.COPY_READ_BUFFER, null);
    gl.bindVertexArray(null);
    for (const b of made) gl.deleteBuffer(b);
    gl.deleteBuffer(result); gl.deleteTransformFeedback(tf); gl.deleteVertexArray(vao); gl.deleteProgram(prog);
    const rows = [];
    for (let i = 0; i < S; i++) rows.push(Array.from(got.subarray(i * comp, (i + 1) * comp)));
    return rows;
  },

  // the judging rule of shadelab.teach.judging, as lesson_data's docstring states it for a port
  judge(l, got) {
    const {rtol, atol} = l.tolerance;
    const close = (a, b, i) => a[i].every((x, c) => Number.isFinite(x) && Math.abs(x - b[i][c]) <= atol + rtol * Math.abs(b[i][c]));
    const S = got.length, ok = [];
    for (let i = 0; i < S; i++) ok.push(close(got, l.samples.expected, i));
    if (ok.every(Boolean)) return {passed: true, failed: 0, first: null, mistakes: [], count: S};
    const mistakes = l.mistakes.filter(m => m.model !== null
      ? got.every((_, i) => close(got, m.model, i))
      : ok.every((o, i) => o || m.explains[i])).map(m => m.id);
    return {passed: false, failed: ok.filter(o => !o).length, first: ok.indexOf(false), mistakes, count: S};
  },

  check(app) {      // {compiled, passed, failed, count, first, mistakes, text, hints}
    const l = app.lesson.data;
    if (app.errors.length) return {compiled: false, passed: false, text: "does not compile: see the errors above the picture", hints: []};
    if (!l.harness) return this.pixelCheck(app, l);
    let got;
    try { got = this.run(app, l, {[l.chunk]: app.overrides[l.chunk]}); }    // the student's file alone, as the CLI
    catch (e) { return {compiled: false, passed: false, text: "the check's harness does not compile: " + e.message, hints: []}; }
    const v = Object.assign({compiled: true}, this.judge(l, got));
    const s = l.samples, f = v => fmt4g(v + 0);      // a zero of either sign as 0, as samples.number_text
    const num = x => x.length === 1 ? f(x[0]) : "(" + x.map(f).join(", ") + ")";
    v.got = got;
    // the words of `shadelab exercise check` (steps.samples_step, steps.verdict)
    v.text = v.passed ? `${v.count} sampled inputs match ${l.source}` :
      `${v.failed} of ${v.count} sampled inputs differ from ${l.source}; the first: ${s.category[v.first]} gives ` +
      `${num(got[v.first])}, expected ${num(s.expected[v.first])}: ${s.calls[v.first]}`;
    v.hints = v.mistakes.map(id => l.mistakes.find(m => m.id === id).hint);
    const stubbed = untouched(l, app.overrides[l.chunk] || "");
    if (!v.passed && stubbed.length)                // as check.check_job notes it
      v.note = `note: ${stubbed.join(", ")} in ${l.name}.glsl is still the stub: fill in its TODO`;
    return v;
  },

  // a stage (5.3, 5.4) judged per pixel, as steps.stage_samples: a coarse sphere at 128 x 128 with
  // your program against the chapter's (in this page, where the CLI takes the NumPy rasterizer's);
  // a mistake's hint where your pixels equal that mistake's on every request (l.stage.shadings:
  // the chapter's render with another shading; l.stage.models: the chapter's chunk with the
  // check's own edits, run for real)
  pixelCheck(app, l) {
    const st = l.stage, r = app.renderer, keep = r.programs, sets = {yours: {[l.chunk]: app.overrides[l.chunk]}, chapter: {}};
    for (const m of st.models)
      sets[m.id] = {[l.chunk]: m.edits.reduce((text, [a, b]) => text.split(a).join(b), GLSL[l.chunk])};
    const built = {};
    for (const [k, o] of Object.entries(sets)) built[k] = r.compile("plain", o).built;
    const shot = (set, scene) => {
      const frame = buildFrame(scene);
      r.programs = set;
      r.render(frame, "plain", r.target(frame.width, frame.height));
      return r.read(frame);
    };
    const lines = [], shots = [];
    for (const q of st.requests) {
      const scene = Object.assign(State.scene(State.fromScene(q.scene)), {width: q.width, height: q.height,
        shading: q.shading, slices: q.slices, stacks: q.stacks, axes: q.axes, marker: q.marker},
        "shininess" in q ? {shininess: q.shininess} : {});
      const got = shot(built.yours, scene), expected = shot(built.chapter, scene);
      shots.push([scene, got]);
      const a = agreement(got, expected, q.width);
      if (same(a)) continue;
      const [x, y] = a.max_at, k = (y * q.width + x) * 4;
      lines.push(`${q.scene}: ${((1 - a.within1) * 100).toFixed(2)}% of the pixels differ from the chapter's ` +
                 `${st.shading} shading; the worst: pixel (${x}, ${y}) gives (${got.slice(k, k + 3).join(", ")}), ` +
                 `expected (${expected.slice(k, k + 3).join(", ")})`);
    }
    const passed = lines.length === 0, mistakes = [];
    if (!passed) {
      const models = {};
      for (const [id, shading] of Object.entries(st.shadings))
        models[id] = scene => shot(built.chapter, Object.assign({}, scene, {shading}));
      for (const m of st.models) models[m.id] = scene => shot(built[m.id], scene);
      for (const m of l.mistakes)
        if (models[m.id] && shots.every(([scene, got]) => same(agreement(got, models[m.id](scene), scene.width))))
          mistakes.push(m.id);
    }
    r.programs = keep;
    r.gl.bindFramebuffer(r.gl.FRAMEBUFFER, null);
    for (const set of Object.values(built)) for (const p of Object.values(set)) r.gl.deleteProgram(p.prog);
    const v = {compiled: true, passed, count: st.requests.length, failed: lines.length, first: null, mistakes};
    v.text = passed ? `${st.words} matches the chapter's on every pixel of a coarse sphere ` +
                      `(${st.requests.length} requests)` : lines.join("; ");
    v.hints = mistakes.map(id => l.mistakes.find(m => m.id === id).hint);
    const stubbed = untouched(l, app.overrides[l.chunk] || "");
    if (!passed && stubbed.length) v.note = `note: ${stubbed.join(", ")} in ${l.name}.glsl is still the stub: fill in its TODO`;
    return v;
  },

  show(app, v) {
    const el = app.$("verdict"), hints = app.$("hints");
    el.textContent = (v.passed === true ? "pass: " : v.passed === false ? "FAIL: " : "") + v.text;
    el.className = v.passed === true ? "pass" : v.passed === false ? "fail" : "";
    hints.innerHTML = "";
    for (const h of v.hints) { const li = document.createElement("li"); li.textContent = "hint: " + h; hints.appendChild(li); }
    if (v.note) { const li = document.createElement("li"); li.className = "note"; li.textContent = v.note; hints.appendChild(li); }
    this.last = v;
  },
};

// check.agreement (per pixel, the largest channel difference) and steps._same (99.9% within
// 1/255, none beyond 3/255), on two RGBA images of the same size, top row first
function agreement(a, b, width) {
  let within1 = 0, max = -1, at = [0, 0];
  const count = a.length / 4;
  for (let i = 0; i < count; i++) {
    const diff = Math.max(Math.abs(a[4 * i] - b[4 * i]), Math.abs(a[4 * i + 1] - b[4 * i + 1]), Math.abs(a[4 * i + 2] - b[4 * i + 2]));
    if (diff <= 1) within1++;
    if (diff > max) { max = diff; at = [i % width, Math.floor(i / width)]; }
  }
  return {within1: within1 / count, max_diff: max, max_at: at};
}
const same = a => a.within1 >= 0.999 && a.max_diff <= 3;
