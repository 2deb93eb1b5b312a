// Exercise harness (shadelab exercise check): the shadow demo's shadow_matrix() at sampled planes
// and lights, captured by transform feedback (16 floats, column after column) and compared with
// geometry.shadow_matrix.
#include "chunks/shadow_matrix.glsl"

in vec4 sample_plane;
in vec4 sample_light;
out mat4 result;

void main() {
    result = shadow_matrix(sample_plane, sample_light);
}
