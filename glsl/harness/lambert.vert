// Exercise harness (shadelab exercise check): 5.1.1 lambert() at sampled inputs, captured by
// transform feedback and compared with lighting.lambert.
#include "chunks/lambert.glsl"

in vec3 sample_N;
in vec3 sample_L;
out float result;

void main() {
    result = lambert(sample_N, sample_L);
}
