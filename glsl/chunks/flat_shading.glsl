// GL_FLAT (glShadeModel(GL_FLAT)): light each vertex (5.1-5.2) as Gouraud shading does (5.3),
// but give the whole polygon one colour, its provoking vertex's (the last vertex of each
// triangle, GL's default convention), instead of interpolating.
// One chunk, both stages: the vertex stage lights, the fragment stage only reads.
#ifdef VERTEX_STAGE
flat out vec4 v_color;       // the provoking vertex's intensity, for the whole polygon

void shade_vertex(vec3 P, vec3 N) {
    v_color = light0_color(P, N);
}
#else
flat in vec4 v_color;

vec4 shade_fragment() {
    return v_color;
}
#endif
