// The exact profile's vertex transform (replaces chunks/transform.glsl): the same transform,
// and Mesa's object-space lighting (object_space below).
// The vertex transform: object -> eye (modelview) -> clip (projection), and normals by the
// inverse transpose of the modelview (not renormalised: GL_NORMALIZE is off in the chapter).
// Lines and arrowheads carry no normal of their own: like fixed-function GL they use the
// current normal, the last one glNormal set (use_current_normal).
uniform mat4 MVP;            // projection * modelview, multiplied as Mesa does on the CPU
uniform mat4 MV;             // modelview
uniform mat3 normal_matrix;  // inverse transpose of MV's upper 3x3
uniform bool use_current_normal;
uniform vec3 current_normal;
// Fixed-function GL lights in object space when nothing needs eye space (a directional light,
// the infinite viewer, a rotation-only modelview): the normal is then used as given, and the
// light's L and H arrive already taken back to object space (frame.py lighting_space).
uniform bool object_space;

in vec3 in_P;
in vec3 in_N;

vec3 lighting_normal() {
    vec3 N = use_current_normal ? current_normal : in_N;
    return object_space ? N : normal_matrix * N;
}
