// 5.1.3 The distance factor: the chapter divides the light's terms by a factor that grows
// with the distance dist to the light,
//   d = kc + kl dist + kq dist^2,
// applied to a positional light only (a directional light, w = 0, has d = 1). OpenGL writes
// the same as a multiplier, its attenuation 1 / d (OpenGL 2.1 section 2.14.1).
float distance_factor(vec3 k, float dist) {
    return k.x + k.y * dist + k.z * dist * dist;  // @eq 5.1.3
}
