// The shadow pass, fragment stage: lighting is disabled, the pixel takes the current colour
// (the chapter's glColor4f(0, 0, 0, 0.9)); where --shadow-clip clips the caster at the plane,
// the fragments below it are gone (clip_discard).
#include "chunks/clip_discard.glsl"
in vec4 v_color;
out vec4 frag_color;

void main() {
    clip_discard();
    frag_color = v_color;
}
