// Lighting disabled, fragment stage: the pixel takes the interpolated current colour.
#include "chunks/unlit.glsl"

out vec4 frag_color;

void main() {
    frag_color = shade_fragment();
}
