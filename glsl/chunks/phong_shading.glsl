// 5.4 Phong shading: interpolate the vertex normals (and positions) over the polygon instead,
// make the interpolated normal unit length again, and apply the lighting model at every pixel.
// One chunk, both stages: the vertex stage passes N and P on, the fragment stage lights.
#ifdef VERTEX_STAGE
out vec3 v_P;                // eye-space position, interpolated
out vec3 v_N;                // the normal, interpolated (no longer unit length in between)

void shade_vertex(vec3 P, vec3 N) {
    v_P = P;
    v_N = N;  // @eq 5.4
}
#else
in vec3 v_P;
in vec3 v_N;

vec4 shade_fragment() {
    return light0_color(v_P, normalize(v_N));  // @eq 5.4
}
#endif
