// The exact profile's light0_color: the same model as chunks/basic_lighting.glsl (5.1-5.2),
//   I = Ke + Ka Ia_model + (Ka Ia + Kd Ii max(N.L, 0) + f Ks Is max(cos, 0)^n) / d,
// computed the way Mesa's fixed-function vertex program computes it (ffvertex_prog.c
// build_lighting), so that the gl backend equals real fixed-function GL bit for bit:
// - the sum in Mesa's order: scene colour, then + ambient, + diffuse, + specular;
// - L by RSQ of VP.VP, and the distance factor skipped when it is exactly (1, 0, 0);
// - a directional light's L and H (infinite viewer) computed once on the CPU (light0_L, _H);
// - with n = 0 and an attenuated positional light, Mesa skips its n = 0 shortcut and runs
//   LIT with N.L in every lane: the highlight factor is (N.L)^(N.L) instead of 1
//   (mesa_shininess0_quirk, set for the per-vertex programs; tests/test_equivalence.py).
// It replaces chunks/basic_lighting.glsl in the exact profile (shadelab.shaders) and uses
// light0.glsl, exact/chunks/light0_cpu.glsl, ambient.glsl and lambert.glsl.
uniform bool mesa_shininess0_quirk;

// 5.1.3 as Mesa builds it: inv_dist = RSQ(VP.VP), d = k.(1, dist, dist^2) with 1 = inv_dist * dist,
// so that a light exactly on a vertex (dist = 0) gives the same NaN there as fixed-function GL.
float mesa_distance_factor(vec3 k, float inv_dist) {
    float dist = 1.0 / inv_dist;
    return dot(k, vec3(inv_dist * dist, dist, dist * dist));  // @eq 5.1.3
}

// 5.2 the two cosines: Blinn's N.H with H = normalize(L + V), Phong's R.V with R = reflect(-L, N)
float blinn_cosine(vec3 N, vec3 L, vec3 V) {
    vec3 H = normalize(L + V);  // @eq 5.2.H
    return dot(N, H);
}

float phong_cosine(vec3 N, vec3 L, vec3 V) {
    vec3 R = reflect(-L, N);  // @eq 5.2.R
    return dot(R, V);
}

vec4 light0_color(vec3 P, vec3 N) {
    vec3 L;
    float d = 1.0;
    if (light0.position.w != 0.0) {
        vec3 VP = light0.position.xyz / light0.position.w - P;  // from the point to the light
        float inv_dist = inversesqrt(dot(VP, VP));
        L = VP * inv_dist;
        if (light0.k != vec3(1.0, 0.0, 0.0))   // GL skips the factor when it is exactly d = 1
            d = mesa_distance_factor(light0.k, inv_dist);
    } else {
        L = light0_L;                                            // normalize(position.xyz)
    }
    vec3 V = local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);

    float NdotL = dot(N, L);
    float cosine;
    if (specular_model == PHONG)
        cosine = phong_cosine(N, L, V);
    else if (light0.position.w == 0.0 && !local_viewer)
        cosine = dot(N, light0_H);                               // H = normalize(L + V), once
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
    vec3 lit = (1.0 / d) * vec3(1.0, lambert(N, L), highlight);  // GL's attenuation 1 / d

    vec3 I = ambient(Ka.rgb, Ia_model) + Ke;  // @eq 5.1.2
    I = lit.x * ambient(Ka.rgb, light0.Ia) + I;  // @eq 5.1.2 5.1.3
    I = lit.y * (Kd.rgb * light0.Ii) + I;  // @eq 5.1.1 5.1.3
    I = lit.z * (Ks * light0.Is) + I;  // @eq 5.2.H 5.2.R
    return clamp(vec4(I, Kd.a), 0.0, 1.0);
}
