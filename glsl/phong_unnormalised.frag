// 5.4 without the renormalisation, a debug program (shadelab atlas unnormalised-normals): the
// interpolated normal of phong_shading.glsl is shorter than 1 between vertices, and the
// lighting sees it as it is.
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
    frag_color = light0_color(v_P, v_N);
}
