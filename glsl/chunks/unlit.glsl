// Lighting disabled (glDisable(GL_LIGHTING)): each vertex takes the current colour (glColor),
// which the rasteriser interpolates (constant over a draw here).
// One chunk, both stages: the vertex stage passes the colour on, the fragment stage reads it.
#ifdef VERTEX_STAGE
uniform vec4 color;          // the current colour
out vec4 v_color;

void shade_vertex() {
    v_color = color;
}
#else
in vec4 v_color;

vec4 shade_fragment() {
    return v_color;
}
#endif
