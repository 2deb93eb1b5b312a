// The planar projected shadow (the chapter's myShadowMatrix, Kilgard's shadowMatrix in GLUT's
// dinoshade.c): the matrix that flattens every vertex onto the plane along the ray from the light,
//   M = (P.L) I - L P^T,  plane P = (a, b, c, d) with a x + b y + c z + d = 0, light L = (x, y, z, w),
// P.L over all four components; w = 0 is a directional light. The chapter's shadowMat[4][4] is
// this matrix column after column, as glMultMatrixf reads it, and as a GLSL mat4 is laid out.
mat4 shadow_matrix(vec4 plane, vec4 light) {
    float PdotL = dot(plane, light);
    return PdotL * mat4(1.0) - outerProduct(light, plane);  // outerProduct(c, r) = c r^T
}
