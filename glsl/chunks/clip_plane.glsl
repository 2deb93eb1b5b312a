// A user clip plane (GL 2.1 section 2.12; gl_ClipDistance since GLSL 1.30): the signed distance
// of the vertex to the plane a x + b y + c z + d = 0. Where it is negative GL clips the primitive
// (glEnable(GL_CLIP_DISTANCE0); disabled, the value is ignored). The shadow pass measures it
// before the shadow matrix flattens the caster onto that plane (--shadow-clip), so geometry
// below the floor casts no false shadow.
// GLSL ES 3.00 (WebGL2) has no gl_ClipDistance: a WebGL2 dialect swaps this chunk for one that
// passes the distance on and discards fragments where it is negative.
uniform vec4 clip_plane;   // (a, b, c, d) in the object space of the caster

void clip_distance(vec3 P) {
    gl_ClipDistance[0] = dot(clip_plane, vec4(P, 1.0));
}
