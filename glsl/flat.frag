// GL_FLAT, fragment stage: one colour per polygon, from its provoking vertex.
#include "chunks/flat_shading.glsl"

out vec4 frag_color;

void main() {
    frag_color = shade_fragment();
}
