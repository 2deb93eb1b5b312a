// The planar projected shadow (Kilgard's shadow matrix, the chapter's myShadowMatrix):
//   M = (P.L) I - L P^T  flattens every vertex onto the plane P along the ray from light L.
// The chapter multiplies M onto the modelview (glMultMatrixf) and draws the sphere again with
// lighting disabled in colour (0, 0, 0, 0.9); without blending the shadow is opaque black.
// MVP here is projection * modelview * M, multiplied on the CPU in Mesa's float order.
#include "chunks/transform.glsl"
#include "chunks/unlit.glsl"
#include "chunks/clip_plane.glsl"

void main() {
    shade_vertex();
    clip_distance(in_P);                 // the caster's side of the plane, before M flattens it
    gl_Position = MVP * vec4(in_P, 1.0);
}
