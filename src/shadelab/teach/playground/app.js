// The page: the canvas and its inspector, the error banner, lessons, the chunk editor, the views

const STORE = "shadelab-playground:";
const STUDENT_DIRS = /^chunks\//;          // what the chunk menu lists unless "show all"

const App = {
  overrides: {},
  lesson: null,
  errors: [],
  timing: {},
  link: "",          // "&code=..." where the URL carries the edits (link.js)
  fromLink: false,   // opened from a link: its edits live in the URL, the browser's stored ones are left alone
  async init() {
    const $ = id => document.getElementById(id);
    this.$ = $;
    let urlError = "";
    try { this.state = State.fromURL(location.search); }
    catch (e) { urlError = "URL: " + e.message; this.state = State.fromScene("sphere"); this.state.bare = false; }
    document.body.classList.toggle("bare", this.state.bare);
    this.renderer = Renderer.create($("canvas"));
    if (!this.state.bare) {                  // a bare page is a render request: no stored edits
      this.overrides = new URLSearchParams(location.search).get("lesson") ? {} : this.stored();
      try { Lessons.init(this, new URLSearchParams(location.search).get("lesson")); }
      catch (e) { urlError = "URL: " + e.message; }
      const code = new URLSearchParams(location.search).get("code");
      if (code !== null) {     // the link's edits before the browser's stored ones
        try { this.opened(await Link.decode(code), code); }
        catch (e) { urlError = `URL: code=${code.slice(0, 24)}${code.length > 24 ? "..." : ""}: ${e.message}; ` +
                               "the page opened with your stored edits"; }
      }
    }
    this.build();
    if (urlError) { $("log").textContent = urlError + "\n" + $("log").textContent; $("log").classList.add("error"); }
    if (!this.state.bare) this.controls();
    if (this.fromLink) this.$("link-note").textContent = "opened from a link: its edits are in this page's URL; " +
      "the edits your browser keeps are left as they were (open the page without code= to get them)";
    this.draw();
    if (this.lesson) Lessons.changed(this);
    document.body.dataset.ready = "yes";
  },

  opened(data, code) {     // a link's {lesson, edits} (link.js) become the editor's files
    const lesson = this.lesson ? this.lesson.name : null;
    if (data.lesson !== lesson)
      throw new Error(`its edits are for ${data.lesson ? "the lesson " + data.lesson : "the free editor"}, ` +
                      `not ${lesson ? "the lesson " + lesson : "the free editor"}`);
    this.overrides = lesson ? {[this.lesson.chunk]: this.lesson.stub, ...data.edits} : {...data.edits};
    this.fromLink = true;
    this.link = "&code=" + code;
  },

  async relink() {         // the URL follows the edits: code= while it fits in LINK_MAX characters
    const ticket = this.linkTicket = (this.linkTicket || 0) + 1;
    const edits = {};
    for (const [path, text] of Object.entries(this.overrides))
      if (!(this.lesson && path === this.lesson.chunk && text === this.lesson.stub)) edits[path] = text;
    const code = await Link.encode(this.lesson ? this.lesson.name : null, edits);
    if (ticket !== this.linkTicket) return;                 // a later edit is on its way
    this.link = code && code.length <= LINK_MAX ? "&code=" + code : "";
    const note = this.$("link-note");
    if (!code) note.textContent = "no edit: the link opens the files as shipped";
    else if (code.length <= LINK_MAX) note.textContent = `the link carries your edits (${code.length} characters)`;
    else note.textContent = `your edits take ${code.length} characters in a link, past the ${LINK_MAX} a link ` +
                            "carries: the link leaves them out; download the file to keep them";
    note.classList.toggle("error", code.length > LINK_MAX);
    history.replaceState(null, "", State.toURL(this.state) + Lessons.query() + this.link);
  },

  stored() {
    try { return JSON.parse(localStorage.getItem(STORE + "edits") || "{}"); } catch (e) { return {}; }
  },
  store() {      // a lesson keeps its own file; the playground's other edits are kept outside lessons
    if (this.state.bare || this.fromLink) return;
    try {
      if (!this.lesson) localStorage.setItem(STORE + "edits", JSON.stringify(this.overrides));
      else {
        const text = this.overrides[this.lesson.chunk];
        if (text === undefined || text === this.lesson.stub) localStorage.removeItem(STORE + "lesson:" + this.lesson.name);
        else localStorage.setItem(STORE + "lesson:" + this.lesson.name, text);
      }
    } catch (e) { /* storage off (a private window): edits last until reload */ }
  },

  build() {     // compile every program; keep the last good set when an edit breaks one
    const c = this.renderer.compile(this.state.profile, this.overrides);
    const log = this.$("log");
    this.errors = c.ok ? [] : uniqueErrors(c.results.filter(r => DRAWN.has(r.program)));
    if (c.ok) {
      this.renderer.use(c.built);
      const off = c.results.filter(r => !r.ok);
      log.textContent = `compiled ${c.results.length - off.length} programs as GLSL ES 3.00 (${this.state.profile} profile)` +
        off.map(r => `\nwarning: ${r.program}, which this page never draws, does not build: ` +
                     uniqueErrors([r]).map(e => e.text).join("; ")).join("");
      log.classList.remove("error");
    } else {
      for (const p of Object.values(c.built)) this.renderer.gl.deleteProgram(p.prog);
      log.textContent = this.errors.map(e => `${e.text}  (${e.where.join(", ")})`).join("\n");
      log.classList.add("error");
    }
    if (!this.state.bare) { this.banner(); this.gutter(); }
    return c;
  },

  banner() {    // above the canvas: each distinct error once, a click takes the editor to its line
    const b = this.$("banner"), stale = this.errors.length > 0 && Object.keys(this.renderer.programs).length > 0;
    this.$("picture").classList.toggle("stale", stale);
    b.hidden = !this.errors.length;
    b.textContent = "";
    if (!this.errors.length) return;
    const head = document.createElement("b");
    head.textContent = `${this.errors.length === 1 ? "1 error" : this.errors.length + " errors"}: not compiled` +
      (stale ? "; the picture below is the last one that compiled" : "");
    b.appendChild(head);
    for (const e of this.errors) {
      const row = document.createElement("div");
      row.className = "error";
      const a = document.createElement(e.file ? "a" : "span");
      a.textContent = e.file ? `${e.file}:${e.line}` : "";
      if (e.file) a.addEventListener("click", () => this.goto(e.file, e.line));
      row.appendChild(a);
      const prev = this.previousLine(e);
      row.appendChild(document.createTextNode((e.file ? ": " : "") + e.message +
        (prev ? ` (line ${prev} ends without ';'?)` : "") +
        (e.where.length > 1 ? `  (${e.where.length} programs and stages)` : `  (${e.where[0]})`)));
      b.appendChild(row);
    }
  },

  // a syntax error at a line's first token is often the previous line's missing ';'
  previousLine(e) {
    if (!e.file || !/syntax error/.test(e.message)) return null;
    const text = (this.overrides[e.file] ?? GLSL[e.file] ?? "").split("\n");
    let k = e.line - 2;
    while (k >= 0 && /^\s*(\/\/.*)?$/.test(text[k])) k--;
    const token = /'([^']*)'/.exec(e.message), here = (text[e.line - 1] || "").trim();
    if (k < 0 || !token || !here.startsWith(token[1])) return null;
    return /[;{}]\s*(\/\/.*)?$|^\s*#/.test(text[k]) ? null : k + 1;
  },

  goto(file, line) {
    const $ = this.$;
    if ($("chunk").value !== file) {
      if (![...$("chunk").options].some(o => o.value === file)) { $("show-all").checked = true; this.menu(); }
      $("chunk").value = file;
      this.load();
    }
    const ed = $("editor"), lines = ed.value.split("\n");
    const start = lines.slice(0, line - 1).reduce((s, l) => s + l.length + 1, 0);
    ed.focus();
    ed.setSelectionRange(start, start + (lines[line - 1] || "").length);
    ed.scrollTop = Math.max(0, (line - 5) * 16);
    this.gutter();
  },

  gutter() {    // the line numbers, the error lines of the file shown marked
    const $ = this.$, ed = $("editor"), g = $("gutter");
    if (!ed) return;
    const count = ed.value.split("\n").length, file = $("chunk").value;
    const bad = new Set(this.errors.filter(e => e.file === file).flatMap(e => [e.line, this.previousLine(e)]));
    g.innerHTML = "";
    for (let k = 1; k <= count; k++) {
      const s = document.createElement("span");
      s.textContent = k;
      if (bad.has(k)) { s.className = "err"; s.title = this.errors.filter(e => e.file === file).map(e => `${e.line}: ${e.message}`).join("\n"); }
      g.appendChild(s);
      g.appendChild(document.createTextNode("\n"));
    }
    g.scrollTop = ed.scrollTop;
    g.style.height = ed.clientHeight + "px";
  },

  draw(views = true) {
    const t0 = performance.now(), st = this.state, canvas = this.$("canvas");
    const [w, h] = st.size;
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    canvas.style.width = w + "px"; canvas.style.height = h + "px";
    if (!Object.keys(this.renderer.programs).length) return;
    this.frame = buildFrame(State.scene(st));
    const t1 = performance.now();
    this.renderer.render(this.frame, st.profile, null);
    const t2 = performance.now();
    this.timing = {frame: t1 - t0, render: t2 - t1};
    if (!st.bare) {
      this.$("command").textContent = State.command(st);
      const edited = Object.entries(this.overrides).some(([path, text]) => text !== GLSL[path]);
      this.$("command-note").textContent = edited ? "(with the files as shipped: the command has not your edits)" : "";
      this.specularControls();
      this.inspect(this.picked);
      clearTimeout(this.urlTimer);          // the URL and the views follow when the slider rests
      this.urlTimer = setTimeout(() => history.replaceState(null, "", State.toURL(this.state) + Lessons.query() +
                                                           this.link), 150);
      clearTimeout(this.viewTimer);
      if (views === true) this.views();
      else this.viewTimer = setTimeout(() => this.views(), 150);
    }
  },

  specularControls() {   // a demo that sets no specular material (Ks = 0) has no highlight to tune
    const s = SCENES[this.state.scene], none = s.material_specular.slice(0, 3).every(v => v === 0);
    const why = `the ${this.state.scene} demo sets no specular material (Ks = 0, 0, 0): there is no highlight ` +
                "to change here; the third demo, specular, has one";
    for (const id of ["brillo", "especular", "specular-model"]) {
      this.$(id).disabled = none;
      const label = this.$(id + "-label");
      label.classList.toggle("disabled", none);
      label.title = none ? why : "";
    }
  },

  views() {     // two renders side by side, |difference| x 16, and a split view with a slider
    const st = this.state, r = this.renderer, [w, h] = st.size, images = {};
    const pair = Lessons.pair(this);
    for (const [key, shading, built] of pair) {
      const frame = buildFrame(State.scene(st, shading));
      const keep = r.programs;
      if (built) r.programs = built;
      r.render(frame, st.profile, r.target(w, h));
      r.programs = keep;
      images[key] = r.read(frame);
    }
    const diff = new Uint8ClampedArray(w * h * 4);
    for (let i = 0; i < diff.length; i += 4) {
      for (let c = 0; c < 3; c++) diff[i + c] = Math.abs(images.a[i + c] - images.b[i + c]) * 16;
      diff[i + 3] = 255;
    }
    images.difference = diff;
    this.images = images;
    for (const v of ["a", "b", "difference"]) {
      const c = this.$("view-" + v);
      c.width = w; c.height = h;
      c.getContext("2d").putImageData(new ImageData(images[v], w, h), 0, 0);
    }
    this.split();
    r.gl.bindFramebuffer(r.gl.FRAMEBUFFER, null);
  },

  split() {     // the first image left of the slider, the second right of it
    if (!this.images) return;
    const [w, h] = this.state.size, c = this.$("view-split"), k = Math.round(Number(this.$("split").value) / 100 * w);
    c.width = w; c.height = h;
    const px = new Uint8ClampedArray(this.images.b);
    for (let y = 0; y < h; y++) px.set(this.images.a.subarray(y * w * 4, (y * w + k) * 4), y * w * 4);
    for (let y = 0; y < h && k > 0 && k < w; y++) px.set([255, 255, 255, 255], (y * w + k) * 4);
    c.getContext("2d").putImageData(new ImageData(px, w, h), 0, 0);
  },

  inspect(p) {  // the read-out and the arrows at the picked pixel, from the frame just drawn
    const o = this.$("overlay"), [w, h] = this.state.size;
    if (o.width !== w || o.height !== h) { o.width = w; o.height = h; }
    const g = o.getContext("2d");
    g.clearRect(0, 0, w, h);
    if (!p || !this.frame) return null;
    const r = Inspector.at(this.frame, p[0], p[1], this.state.profile);
    const gl = this.renderer.gl, px = new Uint8Array(4);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.readPixels(p[0], h - 1 - p[1], 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    r.rendered = Array.from(px.slice(0, 3));
    r.edited = Object.keys(this.overrides).length > 0;
    this.$("inspector").innerHTML = inspectorHTML(r, this.state.profile);
    g.strokeStyle = "#fff"; g.lineWidth = 1;
    g.strokeRect(p[0] - 3.5, p[1] - 3.5, 8, 8);
    if (r.hit && r.N) for (const a of Inspector.arrows(this.frame, r)) drawArrow(g, a);
    return r;
  },

  load() {
    const $ = this.$, f = $("chunk").value;
    $("editor").value = this.overrides[f] ?? (this.lesson && f === this.lesson.chunk ? this.lesson.stub : GLSL[f]);
    this.gutter();
  },

  menu() {      // the chunks a student reads; the rest (preludes, harnesses, dialects, exact/) behind "show all"
    const $ = this.$, sel = $("chunk"), was = sel.value, all = $("show-all").checked;
    sel.innerHTML = "";
    const groups = {};
    for (const path of Object.keys(GLSL).sort()) {
      const student = STUDENT_DIRS.test(path);
      if (!student && !all) continue;
      const dir = student ? "chunks: the chapter's equations" : path.includes("/") ? path.split("/")[0] + "/" : "programs";
      if (!groups[dir]) { groups[dir] = document.createElement("optgroup"); groups[dir].label = dir; }
      const o = document.createElement("option");
      o.value = path;
      o.textContent = path + (path in this.overrides ? " (edited)" : "");
      groups[dir].appendChild(o);
    }
    for (const g of Object.values(groups)) sel.appendChild(g);
    sel.value = [...sel.options].some(o => o.value === was) ? was : "chunks/basic_lighting.glsl";
  },

  edited() {    // the editor's text becomes the file's override (none where it is the file itself)
    const $ = this.$, f = $("chunk").value, text = $("editor").value;
    const base = this.lesson && f === this.lesson.chunk ? null : GLSL[f];
    if (text === base) delete this.overrides[f]; else this.overrides[f] = text;
    this.store();
    this.relink();
    const opt = [...$("chunk").options].find(o => o.value === f);
    if (opt) opt.textContent = f + (f in this.overrides ? " (edited)" : "");
  },

  recompile() {
    this.edited();
    if (this.build().ok) this.draw();
    Lessons.changed(this);
  },

  controls() {
    const $ = this.$, st = this.state;
    const bind = (id, get, set, event = "input") => {
      const el = $(id);
      set(el);
      el.addEventListener(event, () => { get(el); this.draw(event !== "input"); });
    };
    const sceneSel = $("scene");
    sceneSel.value = st.scene;
    sceneSel.addEventListener("change", () => {
      const keep = {size: this.state.size, profile: this.state.profile};
      this.state = Object.assign(State.fromScene(sceneSel.value), keep, {bare: false});
      this.picked = null;
      this.sync();
      this.draw();
    });
    ["x", "y", "z"].forEach((axis, i) => bind("light-" + axis, el => { this.state.light[i] = Number(el.value); this.sync(); },
                                               el => { el.value = st.light[i]; }));
    bind("light-w", el => { this.state.light[3] = Number(el.value); this.distanceControls(); },
         el => { el.value = String(st.light[3]); }, "change");
    for (const id of ["kc", "kl", "kq"]) $(id).addEventListener("input", () => {   // 5.1.3: each >= 0, not all 0
      const k = State.parseK(["kc", "kl", "kq"].map(i => $(i).value).join(","));
      for (const i of ["kc", "kl", "kq"]) $(i).setCustomValidity(k ? "" : "kc, kl, kq: each >= 0, not all 0");
      if (!k) return;
      this.state.k = k;
      this.distanceControls();
      this.draw(false);
    });
    bind("brillo", el => { this.state.brillo = Number(el.value); this.sync(); }, el => { el.value = st.brillo; });
    bind("especular", el => { this.state.especular = el.checked; }, el => { el.checked = st.especular; }, "change");
    bind("lighting", el => { this.state.lighting = el.checked; }, el => { el.checked = st.lighting; }, "change");
    bind("shading", el => { this.state.shading = el.value; }, el => { el.value = st.shading; }, "change");
    bind("specular-model", el => { this.state.specular_model = el.value; }, el => { el.value = st.specular_model; }, "change");
    bind("angle", el => { this.state.angle = Number(el.value); this.sync(); }, el => { el.value = st.angle; });
    bind("tessellation", el => {
      const m = /^(\d+)(?:x(\d+))?$/.exec(el.value.trim());
      const t = m && [+m[1], +(m[2] || m[1])];
      if (t && t[0] >= 3 && t[1] >= 2 && t[0] <= 1024 && t[1] <= 1024) this.state.tessellation = t;
    }, el => { el.value = st.tessellation.join("x"); }, "change");
    bind("axes", el => { this.state.axes = el.checked; }, el => { el.checked = st.axes; }, "change");
    bind("marker", el => { this.state.marker = el.checked; }, el => { el.checked = st.marker; }, "change");
    bind("size", el => {
      const m = /^(\d+)x(\d+)$/.exec(el.value.trim());
      if (m && +m[1] >= 1 && +m[2] >= 1 && +m[1] <= 4096 && +m[2] <= 4096) { this.state.size = [+m[1], +m[2]]; this.picked = null; }
    }, el => { el.value = st.size.join("x"); }, "change");
    bind("profile", el => { this.state.profile = el.value; this.build(); }, el => { el.value = st.profile; }, "change");
    $("split").addEventListener("input", () => this.split());
    $("canvas").addEventListener("click", e => {
      const c = $("canvas"), box = c.getBoundingClientRect();
      this.picked = [Math.floor((e.clientX - box.left) * c.width / box.width),
                     Math.floor((e.clientY - box.top) * c.height / box.height)];
      this.inspect(this.picked);
    });
    // the chunk editor: line numbers, compile as you type, edits kept in the browser's storage
    this.menu();
    if (this.lesson) $("chunk").value = this.lesson.chunk;
    $("chunk").addEventListener("change", () => this.load());
    $("show-all").addEventListener("change", () => { this.menu(); this.load(); });
    this.load();
    const ed = $("editor");
    ed.addEventListener("scroll", () => { $("gutter").scrollTop = ed.scrollTop; });
    ed.addEventListener("input", () => {
      this.gutter();
      clearTimeout(this.typing);
      if ($("live").checked) this.typing = setTimeout(() => this.recompile(), 400);
    });
    new ResizeObserver(() => { $("gutter").style.height = ed.clientHeight + "px"; }).observe(ed);
    $("compile").addEventListener("click", () => { clearTimeout(this.typing); this.recompile(); });
    $("permalink").addEventListener("click", async () => {   // the URL is the link: show it, select it to copy
      clearTimeout(this.typing);
      this.edited();
      await this.relink();
      const url = $("link-url");
      url.hidden = false;
      url.value = location.href;
      url.select();
    });
    $("download").addEventListener("click", () => { const f = Link.file(this); Link.save(f.name, f.text); });
    this.downloadNote();
    $("chunk").addEventListener("change", () => this.downloadNote());
    $("reset").addEventListener("click", () => {
      clearTimeout(this.typing);
      delete this.overrides[$("chunk").value];
      if (this.lesson && $("chunk").value === this.lesson.chunk) this.overrides[this.lesson.chunk] = this.lesson.stub;
      this.store();
      this.relink();
      this.menu();
      this.load();
      if (this.build().ok) this.draw();
      Lessons.changed(this);
    });
    this.sync();
  },

  downloadNote() {   // what the download saves, and the command that checks it
    const f = Link.file(this), name = f.name.replace(/\.glsl$/, "");
    const exercise = (this.lesson || (this.$("chunk").value === `chunks/${name}.glsl` && name in DATA.lessons));
    this.$("download").textContent = "download " + f.name;
    this.$("download-note").textContent = exercise
      ? `saved as DIR/${f.name}: shadelab exercise check ${name} DIR checks it as it is` : "the file as the editor has it";
  },

  sync() {      // the controls' read-outs and values after a change
    const st = this.state, $ = this.$;
    ["x", "y", "z"].forEach((axis, i) => { $("light-" + axis).value = st.light[i]; $("light-" + axis + "-value").textContent = st.light[i]; });
    $("light-w").value = String(st.light[3]);
    $("brillo").value = st.brillo; $("brillo-value").textContent = st.brillo;
    $("angle").value = st.angle; $("angle-value").textContent = st.angle;
    $("especular").checked = st.especular; $("lighting").checked = st.lighting;
    $("shading").value = st.shading; $("specular-model").value = st.specular_model;
    $("tessellation").value = st.tessellation.join("x"); $("axes").checked = st.axes; $("marker").checked = st.marker;
    $("size").value = st.size.join("x"); $("profile").value = st.profile;
    ["kc", "kl", "kq"].forEach((id, i) => { $(id).value = st.k[i]; $(id).setCustomValidity(""); });
    this.distanceControls();
  },

  distanceControls() {   // 5.1.3: d at the sphere's centre; a directional light (w = 0) has no distance
    const st = this.state, $ = this.$, w = st.light[3], directional = w === 0;
    for (const id of ["kc", "kl", "kq"]) {
      $(id).disabled = directional;
      $(id + "-label").classList.toggle("disabled", directional);
      $(id + "-label").title = directional ? "a directional light (w = 0) has no distance: the light's terms are " +
        "not divided by d (chunks/basic_lighting.glsl; OpenGL 2.1 section 2.14.1, att = 1)" : "";
    }
    if (directional) { $("k-value").textContent = "w = 0: d is not used"; return; }
    const dist = F(Math.hypot(st.light[0] / w, st.light[1] / w, st.light[2] / w)), d = distanceFactor(st.k, dist);
    $("k-value").textContent = `at the sphere's centre: dist = ${dist.toFixed(2)}, d = ${d.toPrecision(3)}, ` +
      `the light's terms \u00d7 1/d = ${F(1 / d).toPrecision(3)}`;
  },
};
