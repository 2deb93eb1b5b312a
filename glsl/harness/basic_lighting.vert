// Exercise harness (shadelab exercise check): 5.2 light0_color() at sampled points and normals,
// under the uniforms of one batch, captured by transform feedback and compared with
// lighting.light0_color.
#include "chunks/light0.glsl"
#include "exact/chunks/light0_cpu.glsl"
#include "chunks/ambient.glsl"
#include "chunks/lambert.glsl"
#include "chunks/distance_factor.glsl"
#include "chunks/specular_blinn.glsl"
#include "chunks/specular_phong.glsl"
#include "chunks/basic_lighting.glsl"

in vec3 sample_P;
in vec3 sample_N;
out vec4 result;

void main() {
    result = light0_color(sample_P, sample_N);
}
