// The chapter's geometry (geometry.py): gluSphere in Mesa's triangle order, the floor, ejes()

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
