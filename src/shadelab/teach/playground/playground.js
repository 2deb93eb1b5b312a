// shadelab playground: the chapter's three demos in WebGL2, from the glsl/ files inlined in this page.
// Each stage follows shadelab's pipeline, one named step after another, as the Python does:
//   the include rule (shaders.py) -> the matrices (glmath.py, float32 in Mesa's order) ->
//   gluSphere, the floor, ejes() (geometry.py) -> the paint body replayed (frame.py) ->
//   one WebGL2 draw per Draw with its uniforms (backends/gl.py).
// Every float32 operation is Math.fround of the exact double result, which is what IEEE float32
// arithmetic gives for + - * / and sqrt; so the matrices and vertices are those of the Python side.
"use strict";

const F = Math.fround;
const DATA = JSON.parse(document.getElementById("shadelab-data").textContent);

// ============================================================================================
// 1. The include rule (src/shadelab/shaders.py): prelude, stage define, flat #include lists
//    (a chunk includes nothing), each chunk once per stage; a path is looked up in the editor's
//    overrides, then glsl/exact/ (the exact profile), then glsl/DIALECT/, then glsl/; a path
//    that starts with a layer (exact/, es300/) is spliced only where that layer is in force.
// ============================================================================================

const GLSL = {};
for (const el of document.querySelectorAll('script[type="x-shader/x-glsl"]')) GLSL[el.dataset.path] = el.textContent;
const INCLUDE = /^\s*#include\s+"([^"]+)"\s*$/;
const LOG_LINE = /(^|[^\w.:/])0:(\d+)\b/g;

const LAYERS = ["exact", ...DATA.dialects];

function resolve(rel, dialect, profile, overrides) {
  if (overrides && rel in overrides) return [rel + " (edited)", overrides[rel]];
  const inForce = (profile === "exact" ? ["exact"] : []).concat([dialect]);
  const head = rel.split("/")[0];
  if (LAYERS.includes(head) && !inForce.includes(head)) return null;
  for (const layer of inForce.map(x => x + "/").concat([""]))
    if ((layer + rel) in GLSL) return [layer + rel, GLSL[layer + rel]];
  throw new Error("glsl/" + rel + " is missing (included by a shader)");
}

function assemble(name, stage, dialect, profile, overrides) {
  const lines = [], origins = [], files = [], seen = new Set([name]);
  function splice(rel, included) {
    const found = resolve(rel, dialect, profile, overrides);
    if (found === null) return;
    const [label, text] = found;
    files.push(label);
    const src = text.split("\n");
    if (src.length && src[src.length - 1] === "") src.pop();           // Python's splitlines()
    src.forEach((line, k) => {
      const m = INCLUDE.exec(line);
      if (m && included)
        throw new Error(`${label}:${k + 1}: a chunk includes nothing (#include "${m[1]}"): the program names every chunk it uses, in order`);
      if (m) {
        if (!seen.has(m[1])) { seen.add(m[1]); splice(m[1], true); }
      } else { lines.push(line); origins.push([label, k + 1]); }
    });
  }
  if (stage) { splice("preludes/" + dialect + ".glsl", false); splice("preludes/" + stage + ".glsl", false); }
  splice(name, false);
  return {text: lines.join("\n") + "\n", origins, files};
}

function mapLog(log, shader) {
  return log.replace(LOG_LINE, (all, before, n) => {
    const o = shader.origins[Number(n) - 1];
    return before + (o ? o[0] + ":" + o[1] : "?:" + n);
  });
}

// ============================================================================================
// 2. The GL matrix stack (glmath.py): [row][col] as rows of a Float32Array(16), r * 4 + c
// ============================================================================================

const M = {
  identity() { const m = new Float32Array(16); m[0] = m[5] = m[10] = m[15] = 1; return m; },
  mul(a, b) {        // Mesa's matmul4 order: ((a0 b0 + a1 b1) + a2 b2) + a3 b3, float32 each step
    const p = new Float32Array(16);
    for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) {
      let s = F(a[r * 4] * b[c]);
      s = F(s + F(a[r * 4 + 1] * b[4 + c]));
      s = F(s + F(a[r * 4 + 2] * b[8 + c]));
      p[r * 4 + c] = F(s + F(a[r * 4 + 3] * b[12 + c]));
    }
    return p;
  },
  perspective(fovy, aspect, near, far) {   // gluPerspective: double, stored as float
    const radians = fovy / 2 * Math.PI / 180, dz = far - near, sine = Math.sin(radians);
    const cot = Math.cos(radians) / sine, m = new Float32Array(16);
    m[0] = cot / aspect; m[5] = cot; m[10] = -(far + near) / dz; m[14] = -1; m[11] = -2 * near * far / dz;
    return m;
  },
  normalizeGLU(v) {  // GLU's normalize(): float sum of squares, sqrt in double, float divides
    let s = F(F(v[0] * v[0]) + F(v[1] * v[1]));
    s = F(s + F(v[2] * v[2]));
    const r = F(Math.sqrt(s));
    return r === 0 ? v : [F(v[0] / r), F(v[1] / r), F(v[2] / r)];
  },
  cross(a, b) {
    return [F(F(a[1] * b[2]) - F(a[2] * b[1])), F(F(a[2] * b[0]) - F(a[0] * b[2])), F(F(a[0] * b[1]) - F(a[1] * b[0]))];
  },
  lookAt(eye, center, up) {   // gluLookAt: float vectors, glMultMatrixf, then glTranslated(-eye)
    let forward = [0, 1, 2].map(i => F(center[i] - eye[i]));
    let upv = up.map(F);
    forward = M.normalizeGLU(forward);
    const side = M.normalizeGLU(M.cross(forward, upv));
    upv = M.cross(side, forward);
    const m = M.identity();
    for (let c = 0; c < 3; c++) { m[c] = side[c]; m[4 + c] = upv[c]; m[8 + c] = F(-forward[c]); }
    return M.translate(m, -eye[0], -eye[1], -eye[2]);
  },
  translate(m0, x, y, z) {     // glTranslatef: column 3 updated in float
    const m = Float32Array.from(m0);
    x = F(x); y = F(y); z = F(z);
    for (let r = 0; r < 4; r++) {
      let col = F(F(m[r * 4] * x) + F(m[r * 4 + 1] * y));
      col = F(col + F(m[r * 4 + 2] * z));
      m[r * 4 + 3] = F(col + m[r * 4 + 3]);
    }
    return m;
  },
  rotation(angle, x, y, z) {   // Mesa _math_matrix_rotate; sinf/cosf of the float radians
    angle = F(angle); x = F(x); y = F(y); z = F(z);
    const radians = F(angle * Math.PI / 180.0);
    let s = F(Math.sin(radians));
    const c = F(Math.cos(radians)), m = M.identity();
    const nz = [x !== 0, y !== 0, z !== 0];
    if (nz.filter(Boolean).length === 1) {
      if (nz[2]) { if (z < 0) s = -s; m[0] = c; m[5] = c; m[1] = -s; m[4] = s; }
      else if (nz[1]) { if (y < 0) s = -s; m[0] = c; m[10] = c; m[2] = s; m[8] = -s; }
      else { if (x < 0) s = -s; m[5] = c; m[10] = c; m[6] = -s; m[9] = s; }
      return m;
    }
    const mag = F(Math.sqrt(F(F(F(x * x) + F(y * y)) + F(z * z))));
    if (mag <= F(1.0e-4)) return m;
    x = F(x / mag); y = F(y / mag); z = F(z / mag);
    const xx = F(x * x), yy = F(y * y), zz = F(z * z), xy = F(x * y), yz = F(y * z), zx = F(z * x);
    const xs = F(x * s), ys = F(y * s), zs = F(z * s), oc = F(1 - c);
    m[0] = F(F(oc * xx) + c); m[1] = F(F(oc * xy) - zs); m[2] = F(F(oc * zx) + ys);
    m[4] = F(F(oc * xy) + zs); m[5] = F(F(oc * yy) + c); m[6] = F(F(oc * yz) - xs);
    m[8] = F(F(oc * zx) - ys); m[9] = F(F(oc * yz) + xs); m[10] = F(F(oc * zz) + c);
    return m;
  },
  rotate(m, angle, x, y, z) { return M.mul(m, M.rotation(angle, x, y, z)); },
  isRotation(m) {             // Mesa's analysis: the upper 3x3 orthonormal within 1e-6 (in double)
    const c = [0, 1, 2].map(j => [m[j], m[4 + j], m[8 + j]]);     // its columns
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const l = c.map(v => dot(v, v));
    const x = [c[0][1] * c[1][2] - c[0][2] * c[1][1], c[0][2] * c[1][0] - c[0][0] * c[1][2],
               c[0][0] * c[1][1] - c[0][1] * c[1][0]];
    const e = (x[0] - c[2][0]) ** 2 + (x[1] - c[2][1]) ** 2 + (x[2] - c[2][2]) ** 2;
    return Math.abs(l[0] - l[1]) < 1e-6 && Math.abs(l[0] - l[2]) < 1e-6 && Math.abs(l[0] - 1) < 1e-6 &&
           Math.abs(dot(c[0], c[1])) < 1e-6 && e < 1e-12;
  },
  normalMatrix(m) {           // inverse transpose of the upper 3x3: the 3x3 itself for a rotation
    const a = [0, 1, 2].map(r => [m[r * 4], m[r * 4 + 1], m[r * 4 + 2]]);
    if (M.isRotation(m)) return Float32Array.from([].concat(...a));
    const det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
              + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    const cof = (r, c) => {
      const rs = [0, 1, 2].filter(i => i !== r), cs = [0, 1, 2].filter(i => i !== c);
      return ((r + c) % 2 ? -1 : 1) * (a[rs[0]][cs[0]] * a[rs[1]][cs[1]] - a[rs[0]][cs[1]] * a[rs[1]][cs[0]]);
    };
    const out = new Float32Array(9);      // (inverse)^T [r][c] = cofactor(r, c) / det
    for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) out[r * 3 + c] = cof(r, c) / det;
    return out;
  },
  transformPoint(m, p) {      // TRANSFORM_POINT, float32, Mesa's order
    const out = new Float32Array(4);
    for (let r = 0; r < 4; r++) {
      let s = F(F(m[r * 4] * p[0]) + F(m[r * 4 + 1] * p[1]));
      s = F(s + F(m[r * 4 + 2] * p[2]));
      out[r] = F(s + F(m[r * 4 + 3] * p[3]));
    }
    return out;
  },
  normalize3(v) {             // NORMALIZE_3FV: float length squared, 1.0f / sqrtf, three multiplies
    const l2 = F(F(F(v[0] * v[0]) + F(v[1] * v[1])) + F(v[2] * v[2]));
    if (l2 === 0) return Float32Array.from(v.slice(0, 3));
    const inv = F(1 / F(Math.sqrt(l2)));
    return Float32Array.from([F(v[0] * inv), F(v[1] * inv), F(v[2] * inv)]);
  },
  infiniteHalfVector(d, eyeZ = [0, 0, 1]) {
    const p = M.normalize3(d);
    return M.normalize3([F(p[0] + eyeZ[0]), F(p[1] + eyeZ[1]), F(p[2] + eyeZ[2])]);
  },
  toObjectDirection(m, v) {   // the inverse (transpose) of a rotation applied to a direction
    const out = new Float32Array(3);
    for (let r = 0; r < 3; r++) out[r] = F(F(F(m[r] * v[0]) + F(m[4 + r] * v[1])) + F(m[8 + r] * v[2]));
    return out;
  },
  columns(m, n) {             // [row][col] -> the column-major array glUniformMatrix*fv takes
    const out = new Float32Array(n * n);
    for (let r = 0; r < n; r++) for (let c = 0; c < n; c++) out[c * n + r] = m[r * n + c];
    return out;
  },
};

// ============================================================================================
// 3. The chapter's geometry (geometry.py): gluSphere in Mesa's triangle order, floor, ejes()
// ============================================================================================

function gluSphere(radius, slices, stacks) {
  const sa = new Float32Array(slices + 1), ca = new Float32Array(slices + 1);
  for (let i = 0; i < slices; i++) { const a = F(2 * Math.PI * i / slices); sa[i] = Math.sin(a); ca[i] = Math.cos(a); }
  sa[slices] = sa[0]; ca[slices] = ca[0];
  const s2b = new Float32Array(stacks + 1), c2b = new Float32Array(stacks + 1);
  const s1b = new Float32Array(stacks + 1), c1b = new Float32Array(stacks + 1);
  for (let j = 0; j <= stacks; j++) {
    const b = F(Math.PI * j / stacks);
    s2b[j] = Math.sin(b); c2b[j] = Math.cos(b); s1b[j] = radius * Math.sin(b); c1b[j] = radius * Math.cos(b);
  }
  s1b[0] = 0; s1b[stacks] = 0;
  const P = [], N = [], T = [];
  const vertex = (p, n) => { P.push(p[0], p[1], p[2]); N.push(n[0], n[1], n[2]); return P.length / 3 - 1; };
  const ringVertex = (j, i) => vertex([F(s1b[j] * sa[i]), F(s1b[j] * ca[i]), c1b[j]],
                                      [F(sa[i] * s2b[j]), F(ca[i] * s2b[j]), c2b[j]]);
  // top fan: apex, then ring 1 for i = slices .. 0
  let apex = vertex([0, 0, radius], [F(sa[0] * s2b[0]), F(ca[0] * s2b[0]), c2b[0]]);
  let first = P.length / 3;
  for (let i = slices; i >= 0; i--) ringVertex(1, i);
  for (let k = 0; k < slices; k++) T.push(apex, first + k, first + k + 1);
  // bottom fan: GLU reads sinCache2a[stacks] (0 where that entry was never set)
  const ok = stacks <= slices;
  apex = vertex([0, 0, -radius], [F((ok ? sa[stacks] : 0) * s2b[stacks]), F((ok ? ca[stacks] : 1) * s2b[stacks]),
                                  c2b[stacks]]);
  first = P.length / 3;
  for (let i = 0; i <= slices; i++) ringVertex(stacks - 1, i);
  for (let k = 0; k < slices; k++) T.push(apex, first + k, first + k + 1);
  // quad strips j = 1 .. stacks - 2: (j + 1, j) pairs, each quad split as Mesa's draw module splits it
  for (let j = 1; j < stacks - 1; j++) {
    const start = P.length / 3;
    for (let i = 0; i <= slices; i++) { ringVertex(j + 1, i); ringVertex(j, i); }
    for (let k = 0; k < slices; k++) {
      const v = start + 2 * k;
      T.push(v + 2, v, v + 3, v, v + 1, v + 3);
    }
  }
  const positions = Float32Array.from(P), normals = Float32Array.from(N);
  return {positions, normals, indices: Uint32Array.from(T), primitive: "triangles",
          lastNormal: normals.slice(normals.length - 3), name: `gluSphere(${radius}, ${slices}, ${stacks})`};
}

function floorQuad(height, size, split) {
  const p = Float32Array.from([-size, height, -size, size, height, -size, size, height, size, -size, height, size]);
  const n = Float32Array.from([0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0]);
  const faces = split === "fan" ? [0, 1, 2, 0, 2, 3] : [0, 1, 3, 1, 2, 3];
  return {positions: p, normals: n, indices: Uint32Array.from(faces), primitive: "triangles",
          lastNormal: n.slice(9), name: `floor (${split})`};
}

const AXES = {positions: Float32Array.from(DATA.axes_lines), normals: null, indices: Uint32Array.from([0, 1, 2, 3, 4, 5]),
              primitive: "lines", lastNormal: null, name: "axes"};
const ARROWS = {positions: Float32Array.from(DATA.arrowheads), normals: null,
                indices: Uint32Array.from([0, 1, 2, 3, 4, 5, 6, 7, 8]), primitive: "triangles", lastNormal: null,
                name: "arrowheads"};

function shadowMatrix(plane, light) {   // M = (P.L) I - L P^T, float32 as myShadowMatrix
  const P = plane.map(F), L = light.map(F);
  const dot = F(F(F(F(P[0] * L[0]) + F(P[1] * L[1])) + F(P[2] * L[2])) + F(P[3] * L[3]));
  const m = new Float32Array(16);
  for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) m[r * 4 + c] = F((r === c ? dot : 0) - F(L[r] * P[c]));
  return m;
}

const meshCache = new Map();
function cached(key, make) { if (!meshCache.has(key)) meshCache.set(key, make()); return meshCache.get(key); }

// ============================================================================================
// 4. The frame (frame.py): the paint body replayed once, every draw with its whole state
// ============================================================================================

const v4 = c => Float32Array.from(c.concat([1, 1, 1, 1].slice(0, 4 - c.length)));

function lightingSpace(s, modelview) {   // Mesa lights in eye space only where it must
  return (s.light_position[3] !== 0 || s.viewer === "local" || !M.isRotation(modelview) ||
          s.specular_model !== "blinn") ? "eye" : "object";
}

function outsideViewVolume(mvp, positions) {
  for (let i = 0; i < positions.length; i += 3) {
    const c = M.transformPoint(mvp, [positions[i], positions[i + 1], positions[i + 2], 1]);
    if (Math.abs(c[0]) > c[3] || Math.abs(c[1]) > c[3] || Math.abs(c[2]) > c[3]) return true;
  }
  return false;
}

function buildFrame(s) {
  const projection = M.perspective(s.fovy, s.width / s.height, s.near, s.far);
  const view = M.lookAt(s.eye, s.center, s.up);
  const position = M.transformPoint(view, s.light_position);            // iluminacion(): glLightfv
  const light = {position, Ia: v4(s.light_ambient), Ii: v4(s.light_diffuse), Is: v4(s.light_specular),
                 k: Float32Array.from(s.attenuation), L: M.normalize3(position), H: M.infiniteHalfVector(position)};
  const [KsList, n] = s.specular ? [s.material_specular, s.shininess] : [[0, 0, 0, 1], 0];   // Especular
  const Ks = v4(KsList);
  const model = M.rotate(view, s.angle, 1, 1, 0);                        // glRotatef(angulo, 1, 1, 0)
  const draws = [];
  let current = Float32Array.from([0, 0, 1]);                           // GL's initial current normal

  function draw(name, mesh, modelview, color, lit, program) {
    color = v4(color);
    program = program || (lit ? s.shading : "unlit");
    let space = "eye", light0 = light;
    if ((program === "gouraud" || program === "flat") && lightingSpace(s, modelview) === "object") {
      const Lraw = M.toObjectDirection(modelview, position);
      const eyeZ = [modelview[8], modelview[9], modelview[10]];
      space = "object";
      light0 = Object.assign({}, light, {L: M.normalize3(Lraw), H: M.infiniteHalfVector(Lraw, eyeZ)});
    }
    draws.push({name, mesh, modelview, mvp: M.mul(projection, modelview), color, lit, program, light_space: space,
                light0, material: {Ka: color, Kd: color, Ks, Ke: v4([0, 0, 0]), n},
                current_normal: mesh.normals ? null : Float32Array.from(current),
                normal_matrix: lit ? M.normalMatrix(modelview) : null});
    if (mesh.lastNormal) current = mesh.lastNormal;
  }

  const sphere = cached(`s${s.sphere_radius},${s.slices},${s.stacks}`, () => gluSphere(s.sphere_radius, s.slices, s.stacks));
  draw("sphere", sphere, model, s.sphere_color, s.lighting);
  if (s.floor) {
    let quad = cached(`f${s.floor_height},${s.floor_size},fan`, () => floorQuad(s.floor_height, s.floor_size, "fan"));
    if (s.shading === "flat" || outsideViewVolume(M.mul(projection, model), quad.positions))
      quad = cached(`f${s.floor_height},${s.floor_size},p`, () => floorQuad(s.floor_height, s.floor_size, "pipeline"));
    draw("floor", quad, model, s.floor_color, s.lighting);
  }
  if (s.shadow && s.lighting) {     // glDisable(GL_LIGHTING); glColor4f(0,0,0,0.9); myShadowMatrix; gluSphere
    const plane = [0, 1, 0, -(s.floor_height + s.shadow_lift)];
    draw("shadow", sphere, M.mul(model, shadowMatrix(plane, s.light_position)), s.shadow_color, false, "shadow");
  }
  if (s.axes) {
    draw("axes", AXES, model, s.axes_color, s.lighting);
    draw("arrowheads", ARROWS, model, s.axes_color, s.lighting);
  }
  if (s.marker && s.lighting) {
    const [x, y, z] = s.light_position;
    const marker = cached(`s${s.marker_radius},${s.marker_slices},${s.marker_stacks}`,
                          () => gluSphere(s.marker_radius, s.marker_slices, s.marker_stacks));
    draw("marker", marker, M.translate(model, x, y, z), s.marker_color, true);
  }
  return {width: s.width, height: s.height, projection, view, clear: s.clear_color, light,
          Ia_model: v4(s.model_ambient), local_viewer: s.viewer === "local",
          specular_model: s.specular_model, draws};
}

// the uniforms of a draw (backends/gl.py uniform_values), by GLSL name
const IDENTITY3 = Float32Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]);   // object space: normals as given
function uniformValues(frame, d, profile) {
  const values = {MVP: d.mvp, color: d.color};
  if (!d.lit) return values;
  const L = d.light0, m = d.material;
  Object.assign(values, {
    MV: d.modelview, normal_matrix: d.normal_matrix, use_current_normal: d.current_normal !== null,
    current_normal: d.current_normal || Float32Array.from([0, 0, 1]),
    "light0.position": L.position, "light0.Ia": L.Ia.slice(0, 3), "light0.Ii": L.Ii.slice(0, 3),
    "light0.Is": L.Is.slice(0, 3), "light0.k": L.k, Ia_model: frame.Ia_model.slice(0, 3),
    local_viewer: frame.local_viewer, specular_model: frame.specular_model === "phong" ? 1 : 0,
    Ka: m.Ka, Kd: m.Kd, Ks: m.Ks.slice(0, 3), Ke: m.Ke.slice(0, 3), n: m.n,
  });
  if (profile === "exact") Object.assign(values, {
    light0_L: L.L, light0_H: L.H,
    mesa_shininess0_quirk: d.program === "gouraud" || d.program === "flat",
  }, d.light_space === "object" ? {normal_matrix: IDENTITY3} : {});
  return values;
}

// ============================================================================================
// 5. WebGL2: programs, buffers, one draw per Draw
// ============================================================================================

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
    for (const d of frame.draws) {
      const p = this.programs[d.program];
      gl.useProgram(p.prog);
      for (const [name, value] of Object.entries(uniformValues(frame, d, profile)))
        if (name in p.uniforms) this.setUniform(p.uniforms[name], value);
      const b = this.meshBuffers(d.mesh);
      gl.bindVertexArray(b.vao);
      gl.drawElements(d.mesh.primitive === "lines" ? gl.LINES : gl.TRIANGLES, b.count, gl.UNSIGNED_INT, 0);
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

// ============================================================================================
// 6. The controls: the chapter's scrollbars x, y, z, "Brillo", "Especular", the flag l, and
//    shading, Blinn/Phong, tessellation, angle; the URL sets every one of them
// ============================================================================================

const SCENES = DATA.scenes;
const State = {
  fromScene(name) {
    const s = SCENES[name];
    return {scene: name, size: [s.width, s.height], shading: s.shading, specular_model: s.specular_model,
            light: s.light_position.slice(), brillo: s.shininess, especular: s.specular, lighting: s.lighting,
            angle: s.angle, tessellation: [s.slices, s.stacks], axes: s.axes, marker: s.marker, profile: "plain"};
  },
  fromURL(search) {
    const q = new URLSearchParams(search);
    const name = q.get("scene") || "sphere";
    if (!(name in SCENES)) throw new Error(`scene=${name}: one of ${Object.keys(SCENES).join(", ")}`);
    const st = State.fromScene(name);
    const num = (k, lo, hi) => {
      const v = Number(q.get(k));
      if (!Number.isFinite(v) || v < lo || v > hi) throw new Error(`${k}=${q.get(k)}: a number in [${lo}, ${hi}]`);
      return v;
    };
    const flag = k => { if (!["0", "1"].includes(q.get(k))) throw new Error(`${k}=${q.get(k)}: 0 or 1`); return q.get(k) === "1"; };
    const choice = (k, options) => {
      if (!options.includes(q.get(k))) throw new Error(`${k}=${q.get(k)}: one of ${options.join(", ")}`);
      return q.get(k);
    };
    if (q.has("size")) {
      const m = /^(\d+)x(\d+)$/.exec(q.get("size"));
      if (!m || +m[1] < 1 || +m[2] < 1 || +m[1] > 4096 || +m[2] > 4096) throw new Error(`size=${q.get("size")}: WxH`);
      st.size = [+m[1], +m[2]];
    }
    if (q.has("shading")) st.shading = choice("shading", ["gouraud", "phong", "flat"]);
    if (q.has("specular_model")) st.specular_model = choice("specular_model", ["blinn", "phong"]);
    if (q.has("light")) {
      const v = q.get("light").split(",").map(Number);
      if (![3, 4].includes(v.length) || !v.every(Number.isFinite)) throw new Error(`light=${q.get("light")}: x,y,z[,w]`);
      st.light = v.length === 3 ? v.concat([1]) : v;
    }
    if (q.has("brillo")) {        // glMateriali: the slider moves in whole steps
      st.brillo = num("brillo", 0, 128);
      if (!Number.isInteger(st.brillo)) throw new Error(`brillo=${q.get("brillo")}: a whole number 0..128 (glMateriali)`);
    }
    if (q.has("especular")) st.especular = flag("especular");
    if (q.has("lighting")) st.lighting = flag("lighting");
    if (q.has("angle")) st.angle = num("angle", -1e6, 1e6);
    if (q.has("tessellation")) {
      const m = /^(\d+)(?:x(\d+))?$/.exec(q.get("tessellation"));
      const t = m && [+m[1], +(m[2] || m[1])];
      if (!t || t[0] < 3 || t[1] < 2 || t[0] > 1024 || t[1] > 1024) throw new Error(`tessellation=${q.get("tessellation")}: N or SxT`);
      st.tessellation = t;
    }
    if (q.has("axes")) st.axes = flag("axes");
    if (q.has("marker")) st.marker = flag("marker");
    if (q.has("profile")) st.profile = choice("profile", ["plain", "exact"]);
    st.bare = q.get("bare") === "1";
    return st;
  },
  toURL(st) {
    const q = new URLSearchParams({scene: st.scene, size: st.size.join("x"), shading: st.shading,
      specular_model: st.specular_model, light: st.light.join(","), brillo: String(st.brillo),
      especular: st.especular ? "1" : "0", lighting: st.lighting ? "1" : "0", angle: String(st.angle),
      tessellation: st.tessellation.join("x"), axes: st.axes ? "1" : "0", marker: st.marker ? "1" : "0",
      profile: st.profile});
    if (st.bare) q.set("bare", "1");
    return "?" + q.toString();
  },
  scene(st, shading) {       // the Scene the state stands for (scene.py with_overrides)
    return Object.assign({}, SCENES[st.scene], {
      width: st.size[0], height: st.size[1], shading: shading || st.shading, specular_model: st.specular_model,
      light_position: st.light.slice(), shininess: st.brillo, specular: st.especular, lighting: st.lighting,
      angle: st.angle, slices: st.tessellation[0], stacks: st.tessellation[1], axes: st.axes, marker: st.marker});
  },
  command(st) {              // the shadelab render command line of the same request
    return ["shadelab render", st.scene, "--size", st.size.join("x"), "--shading", st.shading,
            "--specular-model", st.specular_model, "--light", st.light.join(","), "--shininess", st.brillo,
            st.especular ? "--specular" : "--no-specular", st.lighting ? "--lighting" : "--no-lighting",
            "--angle", st.angle, "--tessellation", st.tessellation.join("x"), st.axes ? "--axes" : "--no-axes",
            st.marker ? "--marker" : "--no-marker"].join(" ");
  },
};

// ============================================================================================
// 7. The pixel inspector: the chapter's equations again, in JavaScript and float32 (Math.fround
//    after every operation, as a GPU's float32 ALU), from the same frame data the draws used:
//    which triangle GL rasterised at the pixel, its perspective-correct barycentric weights, and
//    light0_color (chunks/basic_lighting.glsl, the plain profile) at the vertices (Gouraud, 5.3)
//    or at the pixel with the interpolated normal (Phong, 5.4)
// ============================================================================================

const V3 = {
  of: a => [F(a[0]), F(a[1]), F(a[2])],
  add: (a, b) => [F(a[0] + b[0]), F(a[1] + b[1]), F(a[2] + b[2])],
  sub: (a, b) => [F(a[0] - b[0]), F(a[1] - b[1]), F(a[2] - b[2])],
  mul: (a, b) => [F(a[0] * b[0]), F(a[1] * b[1]), F(a[2] * b[2])],
  scale: (a, s) => [F(a[0] * s), F(a[1] * s), F(a[2] * s)],
  dot: (a, b) => F(F(F(a[0] * b[0]) + F(a[1] * b[1])) + F(a[2] * b[2])),
  length: a => F(Math.sqrt(V3.dot(a, a))),
  normalize: a => V3.scale(a, F(1 / F(Math.sqrt(V3.dot(a, a))))),     // GLSL: v * inversesqrt(dot(v, v))
  neg: a => [-a[0], -a[1], -a[2]],
};

function mat4Vec(m, v) {           // GLSL m * v for [row][col] m, float32
  const out = [0, 0, 0, 0];
  for (let r = 0; r < 4; r++)
    out[r] = F(F(F(F(m[r * 4] * v[0]) + F(m[r * 4 + 1] * v[1])) + F(m[r * 4 + 2] * v[2])) + F(m[r * 4 + 3] * v[3]));
  return out;
}
function mat3Vec(m, v) {
  return [0, 1, 2].map(r => F(F(F(m[r * 3] * v[0]) + F(m[r * 3 + 1] * v[1])) + F(m[r * 3 + 2] * v[2])));
}

// light0_color(P, N) of chunks/basic_lighting.glsl, every term kept for the read-out
function light0Color(u, P, N) {
  const pos = u["light0.position"];
  let L, d = F(1), dist = null;
  if (pos[3] !== 0) {
    const VP = V3.sub([0, 1, 2].map(i => F(pos[i] / pos[3])), P);
    L = V3.normalize(VP);
    dist = V3.length(VP);
    const k = u["light0.k"];
    d = F(1 / F(F(k[0] + F(k[1] * dist)) + F(F(k[2] * dist) * dist)));
  } else L = V3.normalize(V3.of(pos));
  const V = u.local_viewer ? V3.normalize(V3.neg(P)) : [0, 0, 1];
  const NdotL = V3.dot(N, L), n = F(u.n), lambert = Math.max(NdotL, 0);
  const H = V3.normalize(V3.add(L, V));
  const R = V3.sub(V3.scale(N, F(2 * NdotL)), L);                   // reflect(-L, N) = 2 (N.L) N - L
  const phong = u.specular_model === 1;
  const cosine = phong ? V3.dot(R, V) : V3.dot(N, H);
  const highlight = NdotL <= 0 ? 0 : n === 0 ? 1 : F(Math.pow(Math.max(cosine, 0), n));
  const Ka = V3.of(u.Ka), Kd = V3.of(u.Kd);
  const ambient = V3.add(V3.add(V3.of(u.Ke), V3.mul(Ka, V3.of(u.Ia_model))), V3.scale(V3.mul(Ka, V3.of(u["light0.Ia"])), d));
  const diffuse = V3.scale(V3.scale(V3.mul(Kd, V3.of(u["light0.Ii"])), lambert), d);
  const specular = V3.scale(V3.scale(V3.mul(V3.of(u.Ks), V3.of(u["light0.Is"])), highlight), d);
  const raw = V3.add(V3.add(ambient, diffuse), specular);
  const I = raw.map(x => Math.min(Math.max(x, 0), 1)).concat([Math.min(Math.max(u.Kd[3], 0), 1)]);
  return {P, N, L, V, H, R, NdotL, cosine, cosineName: phong ? "R.V" : "N.H", highlight, n, d, dist,
          ambient, diffuse, specular, I};
}

const Inspector = {
  // the clip-space vertices of a draw, once per frame
  clip(frame, d) {
    frame.clipCache = frame.clipCache || new Map();
    if (!frame.clipCache.has(d)) {
      const p = d.mesh.positions, out = new Float64Array(p.length / 3 * 4);
      for (let i = 0; i < p.length / 3; i++) out.set(mat4Vec(d.mvp, [p[3 * i], p[3 * i + 1], p[3 * i + 2], 1]), 4 * i);
      frame.clipCache.set(d, out);
    }
    return frame.clipCache.get(d);
  },

  // the triangle GL shows at pixel (x, y) (top row 0), by its depth test (LEQUAL, draws in order):
  // for the sample point's NDC (px, py), the clip-space weights b solve
  //   sum b_i (x_i - px w_i) = 0, sum b_i (y_i - py w_i) = 0, sum b_i = 1,
  // which are the perspective-correct weights GL interpolates with (GL ES 3.0 section 3.6.1);
  // the pixel is inside where every b_i >= 0 and inside the near and far planes
  hit(frame, x, y) {
    const W = frame.width, Hh = frame.height;
    const px = (x + 0.5) / W * 2 - 1, py = (Hh - 1 - y + 0.5) / Hh * 2 - 1;
    let best = null, depth = 1;
    for (const d of frame.draws) {
      if (d.mesh.primitive !== "triangles") continue;
      const c = this.clip(frame, d), T = d.mesh.indices;
      let near = null;
      for (let t = 0; t < T.length; t += 3) {
        const i = [T[t], T[t + 1], T[t + 2]];
        const a = i.map(k => c[4 * k] - px * c[4 * k + 3]), b = i.map(k => c[4 * k + 1] - py * c[4 * k + 3]);
        // b0 a0 + b1 a1 + b2 a2 = 0 and the same with b, sum = 1: Cramer on the 2x2 after b2 = 1 - b0 - b1
        const m00 = a[0] - a[2], m01 = a[1] - a[2], m10 = b[0] - b[2], m11 = b[1] - b[2];
        const det = m00 * m11 - m01 * m10;
        if (det === 0) continue;
        const w0 = (-a[2] * m11 + b[2] * m01) / det, w1 = (-m00 * b[2] + m10 * a[2]) / det, w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const w = [w0, w1, w2];
        const cw = w.reduce((s, v, j) => s + v * c[4 * i[j] + 3], 0);
        const cz = w.reduce((s, v, j) => s + v * c[4 * i[j] + 2], 0);
        if (cw <= 0 || cz < -cw || cz > cw) continue;
        const z = (cz / cw) * 0.5 + 0.5;
        if (!near || z <= near.z) near = {z, tri: i, weights: w, t: t / 3};
      }
      if (near && near.z <= depth) { depth = near.z; best = Object.assign(near, {draw: d}); }
    }
    return best;
  },

  // the hit again where no draw's geometry moved (a light or material slider): same meshes, same MVPs
  cachedHit(frame, x, y) {
    const key = [x, y, frame.width, frame.height].concat(frame.draws.map(d => d.mesh.name + ":" + d.mvp.join(","))).join(";");
    if (!this.last || this.last.key !== key) {
      const h = this.hit(frame, x, y);
      this.last = {key, h: h && Object.assign({}, h, {index: frame.draws.indexOf(h.draw)})};
    }
    const h = this.last.h;
    return h && Object.assign({}, h, {draw: frame.draws[h.index]});
  },

  // everything the read-out shows at pixel (x, y)
  at(frame, x, y, profile = "plain") {
    const h = this.cachedHit(frame, x, y);
    if (!h) return {x, y, hit: false, I: frame.clear.slice(0, 3), what: "the clear colour"};
    const d = h.draw, u = uniformValues(frame, d, "plain"), out = {x, y, hit: true, draw: d.name, program: d.program,
      triangle: h.t, vertices: h.tri, weights: h.weights, profile};
    if (!d.lit) return Object.assign(out, {I: Array.from(d.color.slice(0, 3)), what: "unlit: its colour"});
    const pos = d.mesh.positions, nor = d.mesh.normals;
    const vertex = k => {
      const P = mat4Vec(d.modelview, [pos[3 * k], pos[3 * k + 1], pos[3 * k + 2], 1]).slice(0, 3);
      const n0 = d.current_normal ? Array.from(d.current_normal) : [nor[3 * k], nor[3 * k + 1], nor[3 * k + 2]];
      return {P, N: mat3Vec(d.normal_matrix, n0)};
    };
    const vs = h.tri.map(vertex), w = h.weights.map(F);
    const mix = get => [0, 1, 2].map(c => F(F(F(w[0] * get(0)[c]) + F(w[1] * get(1)[c])) + F(w[2] * get(2)[c])));
    const P = mix(j => vs[j].P), Nraw = mix(j => vs[j].N);
    if (d.program === "phong") {
      const N = V3.normalize(Nraw), lit = light0Color(u, P, N);
      return Object.assign(out, lit, {Ninterpolated: Nraw, Nlength: V3.length(Nraw), what: "Phong: lit at the pixel"});
    }
    const lits = vs.map(v => light0Color(u, v.P, v.N));
    if (d.program === "flat") {       // GL's provoking vertex: the last of the triangle
      return Object.assign(out, lits[2], {vertexLights: lits, what: "flat: the last vertex's intensity"});
    }
    const I = mix(j => lits[j].I).concat([lits[0].I[3]]);
    const shown = light0Color(u, P, V3.normalize(Nraw));   // the vectors drawn at the pixel itself
    return Object.assign(out, {P, N: shown.N, L: shown.L, V: shown.V, H: shown.H, R: shown.R,
      cosineName: shown.cosineName, n: shown.n, vertexLights: lits, I,
      ambient: mix(j => lits[j].ambient), diffuse: mix(j => lits[j].diffuse), specular: mix(j => lits[j].specular),
      NdotL: lits.reduce((s, l, j) => s + w[j] * l.NdotL, 0), cosine: lits.reduce((s, l, j) => s + w[j] * l.cosine, 0),
      highlight: lits.reduce((s, l, j) => s + w[j] * l.highlight, 0), d: lits.reduce((s, l, j) => s + w[j] * l.d, 0),
      what: "Gouraud: lit at the three vertices, mixed by the weights"});
  },

  // N, L, V, H, R as arrows from the point, projected as GL projects (eye space -> window)
  arrows(frame, r) {
    const project = p => {
      const c = mat4Vec(frame.projection, [p[0], p[1], p[2], 1]);
      return [(c[0] / c[3] * 0.5 + 0.5) * frame.width, (0.5 - c[1] / c[3] * 0.5) * frame.height];
    };
    const from = project(r.P), len = 0.6;
    return ARROW_KEYS.map(([key, colour]) => ({key, colour, from,
      to: project(V3.add(r.P, V3.scale(r[key], len)))}));
  },
};
const ARROW_KEYS = [["N", "#ffe14d"], ["L", "#ff8c1a"], ["V", "#4dd2ff"], ["H", "#ff4df0"], ["R", "#66ff66"]];

// ============================================================================================
// 8. Lessons (?lesson=NAME): an exercise's stub in the editor and the sampled-input check of
//    `shadelab exercise check` in the page (DATA.lessons: written out of shadelab.teach.evaluate)
// ============================================================================================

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
  // input, captured by transform feedback: (S * components) float32, as evaluate.run_harness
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
    gl.transformFeedbackVaryings(prog, [l.varying], gl.SEPARATE_ATTRIBS);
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

  // lesson_data's judging rule, as stated in its docstring (shadelab.teach.evaluate.judge_data)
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
    const s = l.samples, num = x => x.length === 1 ? fmt4g(x[0]) : "(" + x.map(fmt4g).join(", ") + ")";
    v.got = got;
    // the words of `shadelab exercise check` (exercises.samples_step, evaluate.judge)
    v.text = v.passed ? `${v.count} sampled inputs match lighting.py` :
      `${v.failed} of ${v.count} sampled inputs differ from lighting.py; the first: ${s.category[v.first]} gives ` +
      `${num(got[v.first])}, expected ${num(s.expected[v.first])}: ${s.calls[v.first]}`;
    v.hints = v.mistakes.map(id => l.mistakes.find(m => m.id === id).hint);
    const stubbed = untouched(l, app.overrides[l.chunk] || "");
    if (!v.passed && stubbed.length)                // as exercises.check_result notes it
      v.note = `note: ${stubbed.join(", ")} in ${l.name}.glsl is still the stub: fill in its TODO`;
    return v;
  },

  // 5.4 judged per pixel, as exercises.phong_shading_samples: a coarse sphere at 128 x 128 with your
  // phong program against the chapter's (in this page, where the CLI takes the NumPy rasterizer's
  // per-fragment lighting); a mistake's hint where your pixels equal that mistake's on every
  // request (per_vertex: the chapter's Gouraud shading; the others: the chapter's chunk with the
  // check's own edits, run for real)
  pixelCheck(app, l) {
    const r = app.renderer, keep = r.programs, sets = {yours: {[l.chunk]: app.overrides[l.chunk]}, chapter: {}};
    for (const m of l.pixel_models)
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
    for (const q of l.pixel_requests) {
      const scene = Object.assign(State.scene(State.fromScene(q.scene)), {width: q.width, height: q.height,
        shading: q.shading, slices: q.slices, stacks: q.stacks, axes: q.axes, marker: q.marker},
        "shininess" in q ? {shininess: q.shininess} : {});
      const got = shot(built.yours, scene), expected = shot(built.chapter, scene);
      shots.push([scene, got]);
      const a = agreement(got, expected, q.width);
      if (same(a)) continue;
      const [x, y] = a.max_at, k = (y * q.width + x) * 4;
      lines.push(`${q.scene}: ${((1 - a.within1) * 100).toFixed(2)}% of the pixels differ from the chapter's Phong ` +
                 `shading; the worst: pixel (${x}, ${y}) gives (${got.slice(k, k + 3).join(", ")}), expected ` +
                 `(${expected.slice(k, k + 3).join(", ")})`);
    }
    const passed = lines.length === 0, mistakes = [];
    if (!passed) {
      const models = {per_vertex: scene => shot(built.chapter, Object.assign({}, scene, {shading: "gouraud"}))};
      for (const m of l.pixel_models) models[m.id] = scene => shot(built[m.id], scene);
      for (const m of l.mistakes)
        if (models[m.id] && shots.every(([scene, got]) => same(agreement(got, models[m.id](scene), scene.width))))
          mistakes.push(m.id);
    }
    r.programs = keep;
    r.gl.bindFramebuffer(r.gl.FRAMEBUFFER, null);
    for (const set of Object.values(built)) for (const p of Object.values(set)) r.gl.deleteProgram(p.prog);
    const v = {compiled: true, passed, count: l.pixel_requests.length, failed: lines.length, first: null, mistakes};
    v.text = passed ? `per-fragment lighting matches the chapter's on every pixel of a coarse sphere ` +
                      `(${l.pixel_requests.length} requests)` : lines.join("; ");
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

// check.agreement (per pixel, the largest channel difference) and exercises._same (99.9% within
// 1/255, none beyond 3/255), on two RGBA images of the same size, top row first
function agreement(a, b, width) {
  let within1 = 0, max = -1, at = [0, 0];
  const n = a.length / 4;
  for (let i = 0; i < n; i++) {
    const d = Math.max(Math.abs(a[4 * i] - b[4 * i]), Math.abs(a[4 * i + 1] - b[4 * i + 1]), Math.abs(a[4 * i + 2] - b[4 * i + 2]));
    if (d <= 1) within1++;
    if (d > max) { max = d; at = [i % width, Math.floor(i / width)]; }
  }
  return {within1: within1 / n, max_diff: max, max_at: at};
}
const same = a => a.within1 >= 0.999 && a.max_diff <= 3;

// exercises._bodies and untouched(): a function's body without comments and blank space, and the
// functions of the student's text whose body is still the stub's
const BODY = /^(\w+)\s+(\w+)\s*\([^)]*\)\s*\{\s*$/;
function bodies(text) {
  const out = {};
  let current = null;
  for (const line of text.split(/\r\n|\r|\n/)) {
    const m = BODY.exec(line);
    if (m) { current = m[2]; out[current] = ""; }
    else if (current !== null) {
      if (line.startsWith("}")) current = null;
      else out[current] += line.split("//")[0].replace(/\s+/g, "");
    }
  }
  return out;
}
function untouched(l, text) {
  const stubbed = bodies(l.stub);
  return Object.entries(bodies(text)).filter(([f, body]) => l.stub_functions.includes(f) && stubbed[f] === body)
    .map(([f]) => f);
}

function pyG(v, p) {   // Python's f"{v:.{p}g}"
  if (!Number.isFinite(v)) return Number.isNaN(v) ? "nan" : v > 0 ? "inf" : "-inf";
  if (v === 0) return Object.is(v, -0) ? "-0" : "0";
  const e = Number(v.toExponential(p - 1).split("e")[1]);
  if (e < -4 || e >= p) {
    const [m, x] = v.toExponential(p - 1).split("e");
    const mant = m.includes(".") ? m.replace(/0+$/, "").replace(/\.$/, "") : m;
    return mant + "e" + (x[0] === "-" ? "-" : "+") + x.replace(/^[+-]/, "").padStart(2, "0");
  }
  const t = v.toFixed(Math.max(0, p - 1 - e));
  return t.includes(".") ? t.replace(/0+$/, "").replace(/\.$/, "") : t;
}
function fmt4g(v) {   // evaluate._num for one number
  return Math.abs(v) >= 1e-4 || v === 0 || !Number.isFinite(v) ? pyG(v, 4) : Math.abs(v) < 5e-8 ? "0" : pyG(v, 2);
}

// ============================================================================================
// 9. The page: canvas and its inspector, the error banner, lessons, the chunk editor, the views
// ============================================================================================

const STORE = "shadelab-playground:";
const STUDENT_DIRS = /^chunks\//;          // what the chunk menu lists unless "show all"
const ERROR_LINE = /^(ERROR|WARNING): (.+?):(\d+): (.*)$/;

function uniqueErrors(results) {   // one entry per distinct message, with the programs and stages it came from
  const byText = new Map();
  for (const r of results) {
    if (r.ok) continue;
    for (const raw of r.log.split("\n")) {
      let line = raw.trim(), stage = "";
      const s = /^(vertex|fragment|link): (.*)$/.exec(line);
      if (s) { stage = s[1]; line = s[2].trim(); }
      if (!line || /compilation errors?\.\s+No code generated/i.test(line)) continue;
      line = line.replace(/^(ERROR|WARNING): (.+?) \(edited\):/, "$1: $2:");
      const m = ERROR_LINE.exec(line);
      const e = byText.get(line) || {text: raw.trim().replace(/^(vertex|fragment|link): /, ""), file: m ? m[2] : null,
                                     line: m ? Number(m[3]) : null, message: m ? m[4] : line, where: []};
      e.where.push(r.program + (stage ? " " + stage : ""));
      byText.set(line, e);
    }
  }
  return [...byText.values()];
}

const App = {
  overrides: {},
  lesson: null,
  errors: [],
  timing: {},
  init() {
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
    }
    this.build();
    if (urlError) { $("log").textContent = urlError + "\n" + $("log").textContent; $("log").classList.add("error"); }
    if (!this.state.bare) this.controls();
    this.draw();
    if (this.lesson) Lessons.changed(this);
    document.body.dataset.ready = "yes";
  },

  stored() {
    try { return JSON.parse(localStorage.getItem(STORE + "edits") || "{}"); } catch (e) { return {}; }
  },
  store() {      // a lesson keeps its own file; the playground's other edits are kept outside lessons
    if (this.state.bare) return;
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
      this.specularControls();
      this.inspect(this.picked);
      clearTimeout(this.urlTimer);          // the URL and the views follow when the slider rests
      this.urlTimer = setTimeout(() => history.replaceState(null, "", State.toURL(this.state) + Lessons.query()), 150);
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
    bind("light-w", el => { this.state.light[3] = Number(el.value); }, el => { el.value = String(st.light[3]); }, "change");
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
    $("reset").addEventListener("click", () => {
      clearTimeout(this.typing);
      delete this.overrides[$("chunk").value];
      if (this.lesson && $("chunk").value === this.lesson.chunk) this.overrides[this.lesson.chunk] = this.lesson.stub;
      this.store();
      this.menu();
      this.load();
      if (this.build().ok) this.draw();
      Lessons.changed(this);
    });
    this.sync();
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
  },
};

function drawArrow(g, a) {
  const [x0, y0] = a.from, [x1, y1] = a.to, dx = x1 - x0, dy = y1 - y0, len = Math.hypot(dx, dy);
  g.strokeStyle = g.fillStyle = a.colour;
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
  if (len > 1) {
    const ux = dx / len, uy = dy / len, s = Math.min(8, len / 2);
    g.beginPath(); g.moveTo(x1, y1);
    g.lineTo(x1 - s * ux + s * 0.5 * uy, y1 - s * uy - s * 0.5 * ux);
    g.lineTo(x1 - s * ux - s * 0.5 * uy, y1 - s * uy + s * 0.5 * ux);
    g.closePath(); g.fill();
  } else { g.beginPath(); g.arc(x0, y0, 4, 0, 2 * Math.PI); g.stroke(); }   // along the line of sight
  g.font = "bold 12px sans-serif";
  g.fillText(a.key, x1 + 4, y1 - 4);
}

function inspectorHTML(r, profile) {
  const f = v => (Math.abs(v) < 5e-5 ? 0 : v).toFixed(4), vec = v => "(" + Array.from(v).slice(0, 3).map(f).join(", ") + ")";
  const b = v => Array.from(v).slice(0, 3).map(x => (x * 255).toFixed(1));
  const esc = s => String(s).replace(/[&<>]/g, c => ({"&": "&amp;", "<": "&lt;", ">": "&gt;"})[c]);
  let h = `<p><b>pixel (${r.x}, ${r.y})</b>: ${esc(r.hit ? r.draw + ", " : "")}${esc(r.what)}</p>`;
  if (profile !== "plain") h += `<p class="hint">the read-out follows the plain profile's equations</p>`;
  if (r.edited) h += `<p class="hint">the read-out is the chapter's equations; the picture is your edited chunks'</p>`;
  if (!r.hit || !r.N) return h + `<p>I = ${b(r.I).join(", ")} (of 255)` +
    (r.rendered ? `; the pixel drawn: ${r.rendered.join(", ")}` : "") + "</p>";
  h += '<div class="row"><table><tr><th>eye space</th><th>x</th><th>y</th><th>z</th></tr>';
  for (const [k, c] of ARROW_KEYS) h += `<tr><th><span class="key" style="background:${c}"></span>${k}</th>${Array.from(r[k]).map(v => `<td>${f(v)}</td>`).join("")}</tr>`;
  h += "</table>";
  const terms = ["<table><tr><th>of 255</th><th>R</th><th>G</th><th>B</th></tr>"];
  for (const k of ["ambient", "diffuse", "specular"]) terms.push(`<tr><th>${k}</th>${b(r[k]).map(v => `<td>${v}</td>`).join("")}</tr>`);
  terms.push(`<tr><th><b>I</b> (clamped)</th>${b(r.I).map(v => `<td><b>${v}</b></td>`).join("")}</tr>`);
  if (r.rendered) terms.push(`<tr><th>the pixel drawn</th>${r.rendered.map(v => `<td>${v}</td>`).join("")}</tr>`);
  h += terms.join("") + "</table></div>";
  h += `<p>N.L = ${f(r.NdotL)} &nbsp; ${r.cosineName} = ${f(r.cosine)} &nbsp; (${r.cosineName})^${r.n} = ${f(r.highlight)} &nbsp; d = ${f(r.d)}</p>`;
  if (r.vertexLights && r.program === "gouraud") {
    h += "<p>Gouraud (5.3): the three vertex intensities, mixed by the weights</p><table><tr><th>vertex</th><th>weight</th><th>R</th><th>G</th><th>B</th></tr>";
    r.vertexLights.forEach((l, j) => { h += `<tr><th>${r.vertices[j]}</th><td>${f(r.weights[j])}</td>${b(l.I).map(v => `<td>${v}</td>`).join("")}</tr>`; });
    h += "</table>";
  }
  if (r.Ninterpolated) h += `<p>Phong (5.4): N interpolated ${vec(r.Ninterpolated)}, length ${f(r.Nlength)}; normalised ${vec(r.N)}</p>`;
  return h;
}

// for tests and for the curious: the pipeline's steps, callable from the console
window.shadelab = {assemble, mapLog, M, gluSphere, floorQuad, shadowMatrix, buildFrame, uniformValues, State, Renderer,
                   App, Inspector, Lessons, light0Color, uniqueErrors, compileAll() {     // every program in both profiles
                     return ["plain", "exact"].flatMap(p => {
                       const c = Renderer.compile(p, {});
                       for (const b of Object.values(c.built)) Renderer.gl.deleteProgram(b.prog);
                       return c.results;
                     });
                   }};
window.addEventListener("load", () => App.init());
