// 5.1-5.2 The basic lighting model for light0, per RGB channel (OpenGL 2.1 eq. 2.1):
//   I = Ke + Ka Ia_model + d (Ka Ia + Kd Id max(N.L, 0) + f Ks Is max(cos, 0)^n)
// with f = 1 only where N.L > 0 (no highlight on the dark side), cos = N.H (Blinn) or R.V
// (Phong), and the shininess-0 rule: the highlight factor is 1 wherever N.L > 0.
// The sum is built in the order Mesa's fixed-function program builds it (ffvertex_prog.c):
// scene colour, then + ambient, + diffuse, + specular; the result is clamped to [0, 1].
//
// Mesa quirk, reproduced where the program must equal real fixed-function GL (gouraud, flat):
// with n = 0 and a distance factor (kc, kl, kq) != (1, 0, 0) on a positional light, Mesa's
// fixed-function program skips its n = 0 shortcut and runs LIT with N.L in every lane, so the
// highlight factor is (N.L)^(N.L) instead of 1 (measured: tests/test_equivalence.py).
uniform bool mesa_shininess0_quirk;
#include "chunks/light0.glsl"
#include "chunks/ambient.glsl"
#include "chunks/lambert.glsl"
#include "chunks/distance_factor.glsl"
#include "chunks/specular_blinn.glsl"
#include "chunks/specular_phong.glsl"

vec4 light0_color(vec3 P, vec3 N) {
    vec3 L;
    float d = 1.0;
    if (light0.position.w != 0.0) {
        vec3 VP = light0.position.xyz / light0.position.w - P;  // from the point to the light
        float inv_dist = inversesqrt(dot(VP, VP));
        L = VP * inv_dist;
        if (light0.k != vec3(1.0, 0.0, 0.0))   // GL skips the factor when it is exactly 1
            d = distance_factor(light0.k, inv_dist);
    } else {
        L = light0.L;                                            // normalize(position.xyz)
    }
    vec3 V = local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);

    float NdotL = dot(N, L);
    float cosine;
    if (specular_model == 1)
        cosine = phong_cosine(N, L, V);
    else if (light0.position.w == 0.0 && !local_viewer)
        cosine = dot(N, light0.H);                               // H = normalize(L + V), once
    else
        cosine = blinn_cosine(N, L, V);
    float highlight = 0.0;
    if (NdotL > 0.0) {
        if (n != 0.0) {
            highlight = cosine > 0.0 ? pow(cosine, n) : 0.0;
        } else {
            bool attenuated = light0.position.w != 0.0 && light0.k != vec3(1.0, 0.0, 0.0);
            highlight = mesa_shininess0_quirk && attenuated ? pow(NdotL, NdotL) : 1.0;
        }
    }
    vec3 lit = d * vec3(1.0, lambert(N, L), highlight);

    vec3 I = ambient(Ka.rgb, Ia_model) + Ke;
    I = lit.x * ambient(Ka.rgb, light0.Ia) + I;
    I = lit.y * (Kd.rgb * light0.Id) + I;
    I = lit.z * (Ks * light0.Is) + I;
    return clamp(vec4(I, Kd.a), 0.0, 1.0);
}
