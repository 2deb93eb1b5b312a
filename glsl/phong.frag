// 5.4 Phong shading, fragment stage: the same lighting equation (5.1-5.2) at every fragment,
// with the interpolated normal made unit length again.
#include "chunks/basic_lighting.glsl"
#include "chunks/phong_shading.glsl"

out vec4 frag_color;

void main() {
    frag_color = shade_fragment();
}
