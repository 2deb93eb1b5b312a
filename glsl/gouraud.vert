// 5.3 Gouraud shading, vertex stage: light each vertex (5.1-5.2); the rasteriser interpolates.
// In the exact profile this is the fixed-function-equivalent path: light0 + colour material,
// lit per vertex and clamped per vertex, exactly as GL_SMOOTH fixed-function GL does.
#include "chunks/transform.glsl"
#include "chunks/basic_lighting.glsl"
#include "chunks/gouraud_shading.glsl"

void main() {
    vec3 P = (MV * vec4(in_P, 1.0)).xyz;
    shade_vertex(P, lighting_normal());
    gl_Position = MVP * vec4(in_P, 1.0);
}
