// 5.3 Gouraud shading: apply the lighting model at each vertex, then interpolate the
// intensities linearly over the polygon; each pixel takes the interpolated intensity.
// One chunk, both stages: the vertex stage lights, the fragment stage only reads.
#ifdef VERTEX_STAGE
out vec4 v_color;            // the vertex's intensity, interpolated by the rasteriser

void shade_vertex(vec3 P, vec3 N) {
    v_color = light0_color(P, N);  // @eq 5.3
}
#else
in vec4 v_color;

vec4 shade_fragment() {
    return v_color;  // @eq 5.3
}
#endif
