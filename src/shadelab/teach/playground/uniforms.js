// the uniforms of a draw (backends/gl.py uniform_values), by GLSL name
const IDENTITY3 = Float32Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]);   // object space: normals as given
function uniformValues(frame, draw, profile) {
  const values = {MVP: draw.mvp, color: draw.color};
  if (!draw.lit) return values;
  const L = draw.light0, m = draw.material;
  Object.assign(values, {
    MV: draw.modelview, normal_matrix: draw.normal_matrix, use_current_normal: draw.current_normal !== null,
    current_normal: draw.current_normal || Float32Array.from([0, 0, 1]),
    "light0.position": L.position, "light0.Ia": L.Ia.slice(0, 3), "light0.Ii": L.Ii.slice(0, 3),
    "light0.Is": L.Is.slice(0, 3), "light0.k": L.k, Ia_model: frame.Ia_model.slice(0, 3),
    local_viewer: frame.local_viewer, specular_model: frame.specular_model === "phong" ? 1 : 0,
    Ka: m.Ka, Kd: m.Kd, Ks: m.Ks.slice(0, 3), Ke: m.Ke.slice(0, 3), n: m.n,
  });
  if (profile === "exact") Object.assign(values, {
    light0_L: L.L, light0_H: L.H,
    mesa_shininess0_quirk: draw.program === "gouraud" || draw.program === "flat",
  }, draw.light_space === "object" ? {normal_matrix: IDENTITY3} : {});
  return values;
}
