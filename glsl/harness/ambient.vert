// Exercise harness (shadelab exercise check): 5.1.2 ambient() at sampled inputs, captured by
// transform feedback and compared with lighting.ambient. light0.glsl comes first, as in every
// program that includes ambient.glsl, so its uniforms (Ia_model, light0.Ia) are there to misuse.
#include "chunks/light0.glsl"
#include "chunks/ambient.glsl"

in vec3 sample_Ka;
in vec3 sample_Ia;
out vec3 result;

void main() {
    result = ambient(sample_Ka, sample_Ia);
}
