// Exercise harness (shadelab exercise check): 5.1.3 distance_factor() at sampled inputs, captured
// by transform feedback and compared with lighting.distance_factor.
#include "chunks/distance_factor.glsl"

in vec3 sample_k;
in float sample_dist;
out float result;

void main() {
    result = distance_factor(sample_k, sample_dist);
}
