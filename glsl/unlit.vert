// Lighting disabled, vertex stage: the current colour passes through unlit.
#include "chunks/transform.glsl"
#include "chunks/unlit.glsl"

void main() {
    shade_vertex();
    gl_Position = MVP * vec4(in_P, 1.0);
}
