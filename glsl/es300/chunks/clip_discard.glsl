// The fragment side of the user clip plane in GLSL ES 3.00: discard below the plane.
in float v_clip_distance;

void clip_discard() {
    if (v_clip_distance < 0.0)
        discard;
}
