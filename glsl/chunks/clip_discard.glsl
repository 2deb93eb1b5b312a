// The fragment stage of the user clip plane (OpenGL 2.1 section 2.12): nothing to do where the
// primitive was clipped before it was rasterised (gl_ClipDistance, clip_plane.glsl).
void clip_discard() {
}
