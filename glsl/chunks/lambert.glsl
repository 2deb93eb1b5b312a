// 5.1.1 Lambert's cosine law: diffuse reflection is proportional to N.L (N and L unit
// vectors), and zero when the light is behind the surface:  Id = Ii Kd max(N.L, 0).
float lambert(vec3 N, vec3 L) {
    return max(dot(N, L), 0.0);  // @eq 5.1.1
}
