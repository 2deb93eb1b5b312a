// A user clip plane in GLSL ES 3.00 (WebGL2), which has no gl_ClipDistance: the vertex's signed
// distance to the plane a x + b y + c z + d = 0 goes on to the fragment stage, which discards
// where it is negative (clip_discard.glsl). The coverage is the clipped primitive's, to the
// precision of the interpolated distance.
uniform vec4 clip_plane;   // (a, b, c, d) in the object space of the caster
out float v_clip_distance;

void clip_distance(vec3 P) {
    v_clip_distance = dot(clip_plane, vec4(P, 1.0));
}
