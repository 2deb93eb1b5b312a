#version 330 core
// 5.3 Gouraud shading: light each vertex, then interpolate the intensities.
// This is the fixed-function-equivalent path: light0 + colour material, lit per vertex and
// clamped per vertex, exactly as GL_SMOOTH fixed-function GL does.
#include "chunks/transform.glsl"
#include "chunks/basic_lighting.glsl"

out vec4 v_color;

void main() {
    vec3 P = (MV * vec4(in_P, 1.0)).xyz;
    v_color = light0_color(P, lighting_normal());
    gl_Position = MVP * vec4(in_P, 1.0);
}
