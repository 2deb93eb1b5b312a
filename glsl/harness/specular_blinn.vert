// Exercise harness (shadelab exercise check): 5.2 specular_blinn() at sampled inputs, captured by
// transform feedback and compared with lighting.specular_blinn.
#include "chunks/specular_blinn.glsl"

in vec3 sample_N;
in vec3 sample_L;
in vec3 sample_V;
in float sample_n;
out float result;

void main() {
    result = specular_blinn(sample_N, sample_L, sample_V, sample_n);
}
