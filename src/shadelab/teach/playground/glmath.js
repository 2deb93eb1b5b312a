// The GL matrix stack (glmath.py): [row][col] as rows of a Float32Array(16), r * 4 + c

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
  infiniteHalfVector(dir, eyeZ = [0, 0, 1]) {
    const p = M.normalize3(dir);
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
