// The exact profile's addition to light0 (chunks/light0.glsl): what fixed-function GL computes
// once per light on the CPU (Mesa STATE_LIGHT_POSITION_NORMALIZED, STATE_LIGHT_HALF_VECTOR;
// OpenGL 2.1, section 2.14.1), made by the frame builder in float32 as Mesa makes it.
uniform vec3 light0_L;   // a directional light's unit L = normalize(position.xyz)
uniform vec3 light0_H;   // its Blinn H = normalize(L + V) for the infinite viewer, V = (0, 0, 1)
// Object space: where nothing needs eye space (a directional light, the infinite viewer, a
// modelview that keeps lengths; Mesa main/light.c _mesa_update_tnl_spaces) fixed-function GL
// lights in the object's own space. Such a draw gets light0_L and light0_H taken back to its
// object space and the identity as normal_matrix, so that lighting_normal() (transform.glsl)
// is the normal as given.
