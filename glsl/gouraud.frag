// 5.3 Gouraud shading, fragment stage: the interpolated vertex intensity is the pixel's colour.
// The lighting chunks are named here too, so that gouraud_shading.glsl may light in either stage
// (a 5.3 exercise that lights per fragment compiles, and its mistake is named).
#include "chunks/light0.glsl"
#include "exact/chunks/light0_cpu.glsl"
#include "chunks/ambient.glsl"
#include "chunks/lambert.glsl"
#include "chunks/distance_factor.glsl"
#include "chunks/specular_blinn.glsl"
#include "chunks/specular_phong.glsl"
#include "chunks/basic_lighting.glsl"
#include "chunks/gouraud_shading.glsl"

out vec4 frag_color;

void main() {
    frag_color = shade_fragment();
}
