// light0, the light model and the material: the fixed-function state the chapter sets with
// glLightfv, glLightModelfv, glMaterialfv and glColorMaterial (OpenGL 2.1, section 2.14.1).
// With colour material (GL_FRONT, GL_AMBIENT_AND_DIFFUSE) Ka and Kd are the current colour.
// Ia, Ii and Is are what the light sends; Id = Ii Kd (L.N) is what the surface reflects (5.1.1).

struct Light0 {
    vec4 position;   // GL_POSITION in eye space, captured at glLightfv time; w = 0: directional
    vec3 Ia;         // GL_AMBIENT: the light's ambient intensity Ia (5.1.2)
    vec3 Ii;         // GL_DIFFUSE: the incident intensity Ii of Lambert's law (5.1.1)
    vec3 Is;         // GL_SPECULAR: the incident intensity of the highlight (5.2)
    vec3 k;          // GL_CONSTANT/LINEAR/QUADRATIC_ATTENUATION: kc, kl, kq (5.1.3)
};

uniform Light0 light0;
uniform vec3 Ia_model;      // GL_LIGHT_MODEL_AMBIENT: the scene's ambient intensity Ia (5.1.2)
uniform bool local_viewer;  // GL_LIGHT_MODEL_LOCAL_VIEWER: V = -P (true) or (0, 0, 1) (false)
uniform int specular_model; // the highlight (5.2): BLINN's (N.H)^n, as GL, or PHONG's (R.V)^n
const int BLINN = 0;
const int PHONG = 1;

uniform vec4 Ka;  // ambient reflection coefficient (alpha unused)
uniform vec4 Kd;  // diffuse reflection coefficient; its alpha is the lit alpha
uniform vec3 Ks;  // specular reflection coefficient
uniform vec3 Ke;  // emission (0 in every chapter scene)
uniform float n;  // shininess, 0..128
