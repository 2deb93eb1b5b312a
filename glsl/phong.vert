// 5.4 Phong shading, vertex stage: pass the eye-space position and normal on for
// interpolation; the lighting happens per fragment.
#include "chunks/transform.glsl"
#include "chunks/phong_shading.glsl"

void main() {
    vec3 P = (MV * vec4(in_P, 1.0)).xyz;
    shade_vertex(P, lighting_normal());
    gl_Position = MVP * vec4(in_P, 1.0);
}
