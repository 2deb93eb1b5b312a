// The vertex transform: object -> eye (modelview) -> clip (projection), and normals by the
// inverse transpose of the modelview (not renormalised: GL_NORMALIZE is off in the chapter).
// Lines and arrowheads carry no normal of their own: like fixed-function GL they use the
// current normal, the last one glNormal set (use_current_normal; OpenGL 2.1 section 2.7).
uniform mat4 MVP;            // projection * modelview, multiplied on the CPU as Mesa multiplies
uniform mat4 MV;             // modelview
uniform mat3 normal_matrix;  // the normal into the space light0 is given in: MV's inverse transpose
uniform bool use_current_normal;
uniform vec3 current_normal;

in vec3 in_P;
in vec3 in_N;

vec3 lighting_normal() {
    vec3 N = use_current_normal ? current_normal : in_N;
    return normal_matrix * N;
}
