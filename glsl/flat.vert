// GL_FLAT: light each vertex (5.1-5.2) but give the whole polygon the provoking vertex's
// colour (the last vertex of each triangle, GL's default convention).
#include "chunks/transform.glsl"
#include "chunks/basic_lighting.glsl"

flat out vec4 v_color;

void main() {
    vec3 P = (MV * vec4(in_P, 1.0)).xyz;
    v_color = light0_color(P, lighting_normal());
    gl_Position = MVP * vec4(in_P, 1.0);
}
