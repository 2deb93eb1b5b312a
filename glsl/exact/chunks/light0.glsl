// The exact profile's light0 (replaces chunks/light0.glsl): the same state, plus a directional
// light's unit L and Blinn's H, which fixed-function GL computes once per light on the CPU
// (Mesa STATE_LIGHT_POSITION_NORMALIZED, STATE_LIGHT_HALF_VECTOR; OpenGL 2.1, section 2.14.1).

struct Light0 {
    vec4 position;   // GL_POSITION in eye space, captured at glLightfv time; w = 0: directional
    vec3 Ia;         // GL_AMBIENT of the light (5.1.2)
    vec3 Id;         // GL_DIFFUSE: the light's intensity Il in the Lambert term (5.1.1)
    vec3 Is;         // GL_SPECULAR: Il in the specular term (5.2)
    vec3 k;          // GL_CONSTANT/LINEAR/QUADRATIC_ATTENUATION: kc, kl, kq (5.1.3)
    // a directional light's unit L and, for the infinite viewer, Blinn's H = normalize(L + V):
    // fixed-function GL computes both once per light on the CPU, and so do we (frame.Light)
    vec3 L;
    vec3 H;
};

uniform Light0 light0;
uniform vec3 Ia_model;      // GL_LIGHT_MODEL_AMBIENT: the scene's ambient intensity Ia (5.1.2)
uniform bool local_viewer;  // GL_LIGHT_MODEL_LOCAL_VIEWER: V = -P (true) or (0, 0, 1) (false)
uniform int specular_model; // 0: Blinn (N.H)^n, as GL; 1: Phong (R.V)^n (5.2)

uniform vec4 Ka;  // ambient reflection coefficient (alpha unused)
uniform vec4 Kd;  // diffuse reflection coefficient; its alpha is the lit alpha
uniform vec3 Ks;  // specular reflection coefficient
uniform vec3 Ke;  // emission (0 in every chapter scene)
uniform float n;  // shininess, 0..128
