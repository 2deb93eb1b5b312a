// 5.4 without the renormalisation, a debug program (shadelab atlas unnormalised-normals): the
// interpolated normal is shorter than 1 between vertices, and the lighting sees it as it is.
#include "chunks/basic_lighting.glsl"

in vec3 v_P;
in vec3 v_N;
out vec4 frag_color;

void main() {
    frag_color = light0_color(v_P, v_N);
}
