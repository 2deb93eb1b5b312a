// 5.2 Phong's reflection vector: R = 2 (N.L) N - L; the highlight is (R.V)^n.
float phong_cosine(vec3 N, vec3 L, vec3 V) {
    vec3 R = reflect(-L, N);
    return dot(R, V);
}
