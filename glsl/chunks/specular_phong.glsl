// 5.2 Phong's highlight: the reflection vector R = 2 (N.L) N - L and the highlight (R.V)^n.
// There is no highlight where the light is behind the surface (N.L <= 0), nor where R.V < 0.
// x^0 = 1: shininess 0 gives 1 on the lit side (GLSL leaves pow(0, 0) undefined, so branch).
float specular_phong(vec3 N, vec3 L, vec3 V, float n) {
    if (dot(N, L) <= 0.0)
        return 0.0;
    vec3 R = reflect(-L, N);  // @eq 5.2.R  reflect(I, N) = I - 2 (N.I) N, so R = 2 (N.L) N - L
    float RdotV = max(dot(R, V), 0.0);
    return n == 0.0 ? 1.0 : pow(RdotV, n);  // @eq 5.2.R
}
