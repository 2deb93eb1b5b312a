// The shadow pass, fragment stage: lighting is disabled, the pixel takes the current colour
// (the chapter's glColor4f(0, 0, 0, 0.9)). Where --shadow-clip clips the caster at the plane GL
// has clipped the primitive already (gl_ClipDistance); GLSL ES 3.00 has no gl_ClipDistance, and
// there the fragments below the plane are discarded (es300/chunks/clip_discard.glsl).
#include "chunks/unlit.glsl"
#include "es300/chunks/clip_discard.glsl"

out vec4 frag_color;

void main() {
#ifdef GL_ES
    clip_discard();
#endif
    frag_color = shade_fragment();
}
