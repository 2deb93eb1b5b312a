// 5.2 Blinn's half vector: H = normalize(L + V); the highlight is (N.H)^n.
// With the infinite viewer V = (0, 0, 1), as fixed-function GL has it by default.
float blinn_cosine(vec3 N, vec3 L, vec3 V) {
    vec3 H = normalize(L + V);
    return dot(N, H);
}
