// 5.3 Gouraud shading, fragment stage: the interpolated vertex intensity is the pixel's colour.
#include "chunks/gouraud_shading.glsl"

out vec4 frag_color;

void main() {
    frag_color = shade_fragment();
}
