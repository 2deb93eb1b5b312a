// 5.1.3 The distance factor: the chapter divides the light's terms by a factor that grows
// with the distance dist to the light; OpenGL writes it as a multiplier (its attenuation),
//   d = 1 / (kc + kl dist + kq dist^2),
// applied to a positional light only (a directional light, w = 0, has no distance).
float distance_factor(vec3 k, float dist) {
    return 1.0 / (k.x + k.y * dist + k.z * dist * dist);  // @eq 5.1.3
}
