// The frame (frame.py): the paint body replayed once, every draw with its whole state

const v4 = c => Float32Array.from(c.concat([1, 1, 1, 1].slice(0, 4 - c.length)));

function lightingSpace(s, modelview) {   // Mesa lights in eye space only where it must
  return (s.light_position[3] !== 0 || s.viewer === "local" || !M.isRotation(modelview) ||
          s.specular_model !== "blinn") ? "eye" : "object";
}

function outsideViewVolume(mvp, positions) {
  for (let i = 0; i < positions.length; i += 3) {
    const c = M.transformPoint(mvp, [positions[i], positions[i + 1], positions[i + 2], 1]);
    if (Math.abs(c[0]) > c[3] || Math.abs(c[1]) > c[3] || Math.abs(c[2]) > c[3]) return true;
  }
  return false;
}

function buildFrame(s) {
  const projection = M.perspective(s.fovy, s.width / s.height, s.near, s.far);
  const view = M.lookAt(s.eye, s.center, s.up);
  const position = M.transformPoint(view, s.light_position);            // iluminacion(): glLightfv
  const light = {position, Ia: v4(s.light_ambient), Ii: v4(s.light_diffuse), Is: v4(s.light_specular),
                 k: Float32Array.from(s.attenuation), L: M.normalize3(position), H: M.infiniteHalfVector(position)};
  const [KsList, n] = s.specular ? [s.material_specular, s.shininess] : [[0, 0, 0, 1], 0];   // Especular
  const Ks = v4(KsList);
  const model = M.rotate(view, s.angle, 1, 1, 0);                        // glRotatef(angulo, 1, 1, 0)
  const draws = [];
  let current = Float32Array.from([0, 0, 1]);                           // GL's initial current normal

  function draw(name, mesh, modelview, color, lit, program) {
    color = v4(color);
    program = program || (lit ? s.shading : "unlit");
    let space = "eye", light0 = light;
    if ((program === "gouraud" || program === "flat") && lightingSpace(s, modelview) === "object") {
      const Lraw = M.toObjectDirection(modelview, position);
      const eyeZ = [modelview[8], modelview[9], modelview[10]];
      space = "object";
      light0 = Object.assign({}, light, {L: M.normalize3(Lraw), H: M.infiniteHalfVector(Lraw, eyeZ)});
    }
    draws.push({name, mesh, modelview, mvp: M.mul(projection, modelview), color, lit, program, light_space: space,
                light0, material: {Ka: color, Kd: color, Ks, Ke: v4([0, 0, 0]), n},
                current_normal: mesh.normals ? null : Float32Array.from(current),
                normal_matrix: lit ? M.normalMatrix(modelview) : null});
    if (mesh.lastNormal) current = mesh.lastNormal;
  }

  const sphere = cached(`s${s.sphere_radius},${s.slices},${s.stacks}`, () => gluSphere(s.sphere_radius, s.slices, s.stacks));
  draw("sphere", sphere, model, s.sphere_color, s.lighting);
  if (s.floor) {
    let quad = cached(`f${s.floor_height},${s.floor_size},fan`, () => floorQuad(s.floor_height, s.floor_size, "fan"));
    if (s.shading === "flat" || outsideViewVolume(M.mul(projection, model), quad.positions))
      quad = cached(`f${s.floor_height},${s.floor_size},p`, () => floorQuad(s.floor_height, s.floor_size, "pipeline"));
    draw("floor", quad, model, s.floor_color, s.lighting);
  }
  if (s.shadow && s.lighting) {     // glDisable(GL_LIGHTING); glColor4f(0,0,0,0.9); myShadowMatrix; gluSphere
    const plane = [0, 1, 0, -(s.floor_height + s.shadow_lift)];
    draw("shadow", sphere, M.mul(model, shadowMatrix(plane, s.light_position)), s.shadow_color, false, "shadow");
  }
  if (s.axes) {
    draw("axes", AXES, model, s.axes_color, s.lighting);
    draw("arrowheads", ARROWS, model, s.axes_color, s.lighting);
  }
  if (s.marker && s.lighting) {
    const [x, y, z] = s.light_position;
    const marker = cached(`s${s.marker_radius},${s.marker_slices},${s.marker_stacks}`,
                          () => gluSphere(s.marker_radius, s.marker_slices, s.marker_stacks));
    draw("marker", marker, M.translate(model, x, y, z), s.marker_color, true);
  }
  return {width: s.width, height: s.height, projection, view, clear: s.clear_color, light,
          Ia_model: v4(s.model_ambient), local_viewer: s.viewer === "local",
          specular_model: s.specular_model, draws};
}

// frame.py mesh_beyond_one_clip_plane: the corners of the mesh's bounding box under mvp, in float64,
// all beyond one clip plane (-w <= x, y, z <= w, glmath.CLIP_PLANES) by a margin
function beyondOneClipPlane(mesh, mvp) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity], P = mesh.positions;
  for (let i = 0; i < P.length; i += 3)
    for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], P[i + c]); hi[c] = Math.max(hi[c], P[i + c]); }
  const clip = [];
  for (const x of [lo[0], hi[0]]) for (const y of [lo[1], hi[1]]) for (const z of [lo[2], hi[2]])
    clip.push([0, 1, 2, 3].map(r => mvp[r * 4] * x + mvp[r * 4 + 1] * y + mvp[r * 4 + 2] * z + mvp[r * 4 + 3]));
  const margin = 1e-4 * (Math.max(...clip.flat().map(Math.abs)) + 1);
  return [0, 1, 2].some(axis => [1, -1].some(sign => clip.every(c => c[3] - sign * c[axis] < -margin)));
}

// request.warnings.marker_in_view: can any of puntos(), the small sphere at the light, reach the screen?
function markerInView(s) {
  const f = buildFrame(Object.assign({}, s, {marker: true, lighting: true}));
  return !f.draws.filter(d => d.name === "marker").every(d => beyondOneClipPlane(d.mesh, d.mvp));
}
