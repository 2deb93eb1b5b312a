// 5.2 The basic lighting model for light0, per RGB channel:
//   I = Ke + Ka Ia_model + (Ka Ia + Id + Ks Is highlight) / d,  Id = Kd Ii max(N.L, 0)  (5.1.1)
// the chapter's  I = Ia Ka + [Ii Kd (L.N) + Ks (N.H)^n] / d  in OpenGL's terms (OpenGL 2.1
// eq. 2.1, which multiplies by its attenuation 1 / d): the scene's ambient Ia_model and the
// emission Ke stand outside the distance factor, the light's own ambient Ia inside; highlight is Blinn's (N.H)^n or Phong's (R.V)^n; the result
// is clamped to [0, 1]. It uses light0.glsl, ambient.glsl, lambert.glsl, distance_factor.glsl,
// specular_blinn.glsl and specular_phong.glsl, which a program names before it.
vec4 light0_color(vec3 P, vec3 N) {
    vec3 L;             // the unit vector from the point towards the light
    float d = 1.0;      // the distance factor (5.1.3); a directional light has d = 1
    if (light0.position.w != 0.0) {
        vec3 VP = light0.position.xyz / light0.position.w - P;
        L = normalize(VP);
        d = distance_factor(light0.k, length(VP));
    } else {
        L = normalize(light0.position.xyz);
    }
    vec3 V = local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);  // towards the viewer
    float highlight = specular_model == PHONG ? specular_phong(N, L, V, n) : specular_blinn(N, L, V, n);

    vec3 Id = Kd.rgb * light0.Ii * lambert(N, L);  // @eq 5.1.1 the reflected diffuse
    vec3 I = Ke + ambient(Ka.rgb, Ia_model)  // @eq 5.2.H 5.2.R
           + (1.0 / d) * (ambient(Ka.rgb, light0.Ia) + Id + Ks * light0.Is * highlight);
    return clamp(vec4(I, Kd.a), 0.0, 1.0);
}
