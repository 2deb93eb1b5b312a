// The chapter's equations again, in JavaScript and float32 (Math.fround after every operation, as a
// GPU's float32 ALU): light0_color of chunks/basic_lighting.glsl (the plain profile), every term
// kept, for the pixel inspector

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

// 5.1.3 distance_factor(k, dist) of chunks/distance_factor.glsl: d = kc + kl dist + kq dist^2
function distanceFactor(k, dist) {
  return F(F(k[0] + F(k[1] * dist)) + F(F(k[2] * dist) * dist));
}

// light0_color(P, N) of chunks/basic_lighting.glsl, every term kept for the read-out
function light0Color(u, P, N) {
  const pos = u["light0.position"];
  let L, d = F(1), dist = null;              // a directional light has d = 1
  if (pos[3] !== 0) {
    const VP = V3.sub([0, 1, 2].map(i => F(pos[i] / pos[3])), P);
    L = V3.normalize(VP);
    dist = V3.length(VP);
    d = distanceFactor(u["light0.k"], dist);
  } else L = V3.normalize(V3.of(pos));
  const attenuation = F(1 / d);             // the light's terms divided by d: GL's multiplier 1 / d
  const V = u.local_viewer ? V3.normalize(V3.neg(P)) : [0, 0, 1];
  const NdotL = V3.dot(N, L), n = F(u.n), lambert = Math.max(NdotL, 0);
  const H = V3.normalize(V3.add(L, V));
  const R = V3.sub(V3.scale(N, F(2 * NdotL)), L);                   // reflect(-L, N) = 2 (N.L) N - L
  const phong = u.specular_model === 1;
  const cosine = phong ? V3.dot(R, V) : V3.dot(N, H);
  const highlight = NdotL <= 0 ? 0 : n === 0 ? 1 : F(Math.pow(Math.max(cosine, 0), n));
  const Ka = V3.of(u.Ka), Kd = V3.of(u.Kd);
  const ambient = V3.add(V3.add(V3.of(u.Ke), V3.mul(Ka, V3.of(u.Ia_model))),
                         V3.scale(V3.mul(Ka, V3.of(u["light0.Ia"])), attenuation));
  const diffuse = V3.scale(V3.scale(V3.mul(Kd, V3.of(u["light0.Ii"])), lambert), attenuation);
  const specular = V3.scale(V3.scale(V3.mul(V3.of(u.Ks), V3.of(u["light0.Is"])), highlight), attenuation);
  const raw = V3.add(V3.add(ambient, diffuse), specular);
  const I = raw.map(x => Math.min(Math.max(x, 0), 1)).concat([Math.min(Math.max(u.Kd[3], 0), 1)]);
  return {P, N, L, V, H, R, NdotL, cosine, cosineName: phong ? "R.V" : "N.H", highlight, n, d, dist,
          ambient, diffuse, specular, I};
}
