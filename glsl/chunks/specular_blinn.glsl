// 5.2 Blinn's highlight: the half vector H = (L + V) / |L + V| and the highlight (N.H)^n.
// There is no highlight where the light is behind the surface (N.L <= 0), nor where N.H < 0.
// x^0 = 1: shininess 0 gives 1 on the lit side (GLSL leaves pow(0, 0) undefined, so branch).
float specular_blinn(vec3 N, vec3 L, vec3 V, float n) {
    if (dot(N, L) <= 0.0)
        return 0.0;
    vec3 H = normalize(L + V);  // @eq 5.2.H
    float NdotH = max(dot(N, H), 0.0);
    return n == 0.0 ? 1.0 : pow(NdotH, n);  // @eq 5.2.H
}
