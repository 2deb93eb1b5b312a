#version 330 core
// 5.4 Phong shading: interpolate the normal, renormalise it, and evaluate the same lighting
// equation (5.1-5.2) at every fragment.
#include "chunks/basic_lighting.glsl"

in vec3 v_P;
in vec3 v_N;
out vec4 frag_color;

void main() {
    frag_color = light0_color(v_P, normalize(v_N));
}
