// 5.1.3 The distance factor d, as GL's attenuation: d = 1 / (kc + kl dist + kq dist^2),
// for a positional light; a directional light (w = 0) is not attenuated.
// inv_dist is 1/dist as the fixed-function program has it (RSQ of VP.VP); the vector
// (1, dist, dist^2) is built as Mesa builds it, with 1 = inv_dist * dist, so that a light
// exactly on a vertex (dist = 0) gives the same NaN there as real fixed-function GL.
float distance_factor(vec3 k, float inv_dist) {
    float dist = 1.0 / inv_dist;
    return 1.0 / dot(k, vec3(inv_dist * dist, dist, dist * dist));
}
