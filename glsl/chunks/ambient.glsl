// 5.1.2 Ambient light: the product of many reflections, taken as one constant term Ka Ia, so
// that no face is wholly dark:  I = Ia Ka + Ii Kd (L.N)  (the light model's Ia, and each light's own).
vec3 ambient(vec3 Ka, vec3 Ia) {
    return Ka * Ia;  // @eq 5.1.2
}
