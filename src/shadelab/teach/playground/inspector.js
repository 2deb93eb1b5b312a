// The pixel inspector, from the same frame data the draws used: which triangle GL rasterised at the
// pixel, its perspective-correct barycentric weights, and light0Color at the vertices (Gouraud, 5.3)
// or at the pixel with the interpolated normal (Phong, 5.4)

const Inspector = {
  // the clip-space vertices of a draw, once per frame
  clip(frame, draw) {
    frame.clipCache = frame.clipCache || new Map();
    if (!frame.clipCache.has(draw)) {
      const p = draw.mesh.positions, out = new Float64Array(p.length / 3 * 4);
      for (let i = 0; i < p.length / 3; i++) out.set(mat4Vec(draw.mvp, [p[3 * i], p[3 * i + 1], p[3 * i + 2], 1]), 4 * i);
      frame.clipCache.set(draw, out);
    }
    return frame.clipCache.get(draw);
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
    for (const draw of frame.draws) {
      if (draw.mesh.primitive !== "triangles") continue;
      const c = this.clip(frame, draw), T = draw.mesh.indices;
      let near = null;
      for (let t = 0; t < T.length; t += 3) {
        const i = [T[t], T[t + 1], T[t + 2]];
        const a = i.map(v => c[4 * v] - px * c[4 * v + 3]), b = i.map(v => c[4 * v + 1] - py * c[4 * v + 3]);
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
      if (near && near.z <= depth) { depth = near.z; best = Object.assign(near, {draw}); }
    }
    return best;
  },

  // the hit again where no draw's geometry moved (a light or material slider): same meshes, same MVPs
  cachedHit(frame, x, y) {
    const key = [x, y, frame.width, frame.height].concat(frame.draws.map(draw => draw.mesh.name + ":" + draw.mvp.join(","))).join(";");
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
    const draw = h.draw, u = uniformValues(frame, draw, "plain"), out = {x, y, hit: true, draw: draw.name, program: draw.program,
      triangle: h.t, vertices: h.tri, weights: h.weights, profile};
    if (!draw.lit) return Object.assign(out, {I: Array.from(draw.color.slice(0, 3)), what: "unlit: its colour"});
    const pos = draw.mesh.positions, nor = draw.mesh.normals;
    const vertex = v => {
      const P = mat4Vec(draw.modelview, [pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1]).slice(0, 3);
      const n0 = draw.current_normal ? Array.from(draw.current_normal) : [nor[3 * v], nor[3 * v + 1], nor[3 * v + 2]];
      return {P, N: mat3Vec(draw.normal_matrix, n0)};
    };
    const vs = h.tri.map(vertex), w = h.weights.map(F);
    const mix = get => [0, 1, 2].map(c => F(F(F(w[0] * get(0)[c]) + F(w[1] * get(1)[c])) + F(w[2] * get(2)[c])));
    const P = mix(j => vs[j].P), Nraw = mix(j => vs[j].N);
    if (draw.program === "phong") {
      const N = V3.normalize(Nraw), lit = light0Color(u, P, N);
      return Object.assign(out, lit, {Ninterpolated: Nraw, Nlength: V3.length(Nraw), what: "Phong: lit at the pixel"});
    }
    const lits = vs.map(v => light0Color(u, v.P, v.N));
    if (draw.program === "flat") {       // GL's provoking vertex: the last of the triangle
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
