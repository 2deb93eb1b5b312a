// GL_FLAT, vertex stage: light each vertex (5.1-5.2); the polygon takes its provoking vertex's
// colour. In the exact profile this is the fixed-function equivalent, as gouraud.vert.
#include "chunks/transform.glsl"
#include "chunks/light0.glsl"
#include "exact/chunks/light0_cpu.glsl"
#include "chunks/ambient.glsl"
#include "chunks/lambert.glsl"
#include "chunks/distance_factor.glsl"
#include "chunks/specular_blinn.glsl"
#include "chunks/specular_phong.glsl"
#include "chunks/basic_lighting.glsl"
#include "chunks/flat_shading.glsl"

void main() {
    vec3 P = (MV * vec4(in_P, 1.0)).xyz;
    shade_vertex(P, lighting_normal());
    gl_Position = MVP * vec4(in_P, 1.0);
}
