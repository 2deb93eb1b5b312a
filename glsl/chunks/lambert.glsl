// 5.1.1 Lambert's cosine law: the diffuse Id a surface reflects is proportional to N.L (unit N
// and L), zero when the light is behind it:  Id = Ii Kd max(N.L, 0), Ii the incident intensity.
float lambert(vec3 N, vec3 L) {
    return max(dot(N, L), 0.0);  // @eq 5.1.1
}
