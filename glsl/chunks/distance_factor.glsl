// 5.1.3 The distance factor d, as GL's attenuation: d = 1 / (kc + kl dist + kq dist^2),
// for a positional light; a directional light (w = 0) is not attenuated.
// inv_dist is 1/dist as the fixed-function program has it (RSQ of VP.VP).
float distance_factor(vec3 k, float inv_dist) {
    float dist = 1.0 / inv_dist;
    return 1.0 / dot(k, vec3(1.0, dist, dist * dist));
}
