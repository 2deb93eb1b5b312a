// 5.1.1 Lambert's cosine law: diffuse reflection is proportional to N.L, and zero when
// the light is behind the surface.
float lambert(vec3 N, vec3 L) {
    return max(dot(N, L), 0.0);
}
