// 5.4 Phong shading, vertex stage: pass the eye-space position and normal on for
// interpolation; the lighting happens per fragment. The lighting chunks are named here too, so
// that phong_shading.glsl may light in either stage (the 5.4 exercise starts from Gouraud's).
#include "chunks/transform.glsl"
#include "chunks/light0.glsl"
#include "exact/chunks/light0_cpu.glsl"
#include "chunks/ambient.glsl"
#include "chunks/lambert.glsl"
#include "chunks/distance_factor.glsl"
#include "chunks/specular_blinn.glsl"
#include "chunks/specular_phong.glsl"
#include "chunks/basic_lighting.glsl"
#include "chunks/phong_shading.glsl"

void main() {
    vec3 P = (MV * vec4(in_P, 1.0)).xyz;
    shade_vertex(P, lighting_normal());
    gl_Position = MVP * vec4(in_P, 1.0);
}
