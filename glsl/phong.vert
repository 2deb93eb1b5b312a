#version 330 core
// 5.4 Phong shading, vertex stage: pass the eye-space position and normal on for
// interpolation; the lighting happens per fragment.
#include "chunks/transform.glsl"

out vec3 v_P;
out vec3 v_N;

void main() {
    v_P = (MV * vec4(in_P, 1.0)).xyz;
    v_N = lighting_normal();
    gl_Position = MVP * vec4(in_P, 1.0);
}
