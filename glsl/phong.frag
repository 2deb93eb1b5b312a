// 5.4 Phong shading, fragment stage: the same lighting equation (5.1-5.2) at every fragment,
// with the interpolated normal made unit length again.
#include "chunks/light0.glsl"
#include "exact/chunks/light0_cpu.glsl"
#include "chunks/ambient.glsl"
#include "chunks/lambert.glsl"
#include "chunks/distance_factor.glsl"
#include "chunks/specular_blinn.glsl"
#include "chunks/specular_phong.glsl"
#include "chunks/basic_lighting.glsl"
#include "chunks/phong_shading.glsl"

out vec4 frag_color;

void main() {
    frag_color = shade_fragment();
}
