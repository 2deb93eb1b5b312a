// The controls' state: the chapter's scrollbars x, y, z, "Brillo", "Especular", the flag l, the
// distance factor's kc, kl, kq (5.1.3), and shading, Blinn/Phong, tessellation, angle; the URL sets
// every one of them

const SCENES = DATA.scenes;
const State = {
  fromScene(name) {
    const s = SCENES[name];
    return {scene: name, size: [s.width, s.height], shading: s.shading, specular_model: s.specular_model,
            light: s.light_position.slice(), brillo: s.shininess, especular: s.specular, lighting: s.lighting,
            angle: s.angle, tessellation: [s.slices, s.stacks], axes: s.axes, marker: s.marker, k: s.attenuation.slice(),
            profile: "plain"};
  },
  fromURL(search) {
    const q = new URLSearchParams(search);
    const name = q.get("scene") || "sphere";
    if (!(name in SCENES)) throw new Error(`scene=${name}: one of ${Object.keys(SCENES).join(", ")}`);
    const st = State.fromScene(name);
    const num = (k, lo, hi) => {
      const v = Number(q.get(k));
      if (!Number.isFinite(v) || v < lo || v > hi) throw new Error(`${k}=${q.get(k)}: a number in [${lo}, ${hi}]`);
      return v;
    };
    const flag = k => { if (!["0", "1"].includes(q.get(k))) throw new Error(`${k}=${q.get(k)}: 0 or 1`); return q.get(k) === "1"; };
    const choice = (k, options) => {
      if (!options.includes(q.get(k))) throw new Error(`${k}=${q.get(k)}: one of ${options.join(", ")}`);
      return q.get(k);
    };
    if (q.has("size")) {
      const m = /^(\d+)x(\d+)$/.exec(q.get("size"));
      if (!m || +m[1] < 1 || +m[2] < 1 || +m[1] > 4096 || +m[2] > 4096) throw new Error(`size=${q.get("size")}: WxH`);
      st.size = [+m[1], +m[2]];
    }
    if (q.has("shading")) st.shading = choice("shading", ["gouraud", "phong", "flat"]);
    if (q.has("specular_model")) st.specular_model = choice("specular_model", ["blinn", "phong"]);
    if (q.has("light")) {
      const v = q.get("light").split(",").map(Number);
      if (![3, 4].includes(v.length) || !v.every(Number.isFinite)) throw new Error(`light=${q.get("light")}: x,y,z[,w]`);
      st.light = v.length === 3 ? v.concat([1]) : v;
    }
    if (q.has("brillo")) {        // glMateriali: the slider moves in whole steps
      st.brillo = num("brillo", 0, 128);
      if (!Number.isInteger(st.brillo)) throw new Error(`brillo=${q.get("brillo")}: a whole number 0..128 (glMateriali)`);
    }
    if (q.has("especular")) st.especular = flag("especular");
    if (q.has("lighting")) st.lighting = flag("lighting");
    if (q.has("angle")) st.angle = num("angle", -1e6, 1e6);
    if (q.has("tessellation")) {
      const m = /^(\d+)(?:x(\d+))?$/.exec(q.get("tessellation"));
      const t = m && [+m[1], +(m[2] || m[1])];
      if (!t || t[0] < 3 || t[1] < 2 || t[0] > 1024 || t[1] > 1024) throw new Error(`tessellation=${q.get("tessellation")}: N or SxT`);
      st.tessellation = t;
    }
    if (q.has("attenuation")) {
      const k = State.parseK(q.get("attenuation"));
      if (!k) throw new Error(`attenuation=${q.get("attenuation")}: kc,kl,kq, each >= 0, not all 0`);
      st.k = k;
    }
    if (q.has("axes")) st.axes = flag("axes");
    if (q.has("marker")) st.marker = flag("marker");
    if (q.has("profile")) st.profile = choice("profile", ["plain", "exact"]);
    st.bare = q.get("bare") === "1";
    return st;
  },
  toURL(st) {
    const q = new URLSearchParams({scene: st.scene, size: st.size.join("x"), shading: st.shading,
      specular_model: st.specular_model, light: st.light.join(","), brillo: String(st.brillo),
      especular: st.especular ? "1" : "0", lighting: st.lighting ? "1" : "0", angle: String(st.angle),
      tessellation: st.tessellation.join("x"), axes: st.axes ? "1" : "0", marker: st.marker ? "1" : "0",
      attenuation: st.k.join(","), profile: st.profile});
    if (st.bare) q.set("bare", "1");
    return "?" + q.toString();
  },
  scene(st, shading) {       // the Scene the state stands for (scene.py with_overrides)
    return Object.assign({}, SCENES[st.scene], {
      width: st.size[0], height: st.size[1], shading: shading || st.shading, specular_model: st.specular_model,
      light_position: st.light.slice(), shininess: st.brillo, specular: st.especular, lighting: st.lighting,
      angle: st.angle, slices: st.tessellation[0], stacks: st.tessellation[1], axes: st.axes, marker: st.marker,
      attenuation: st.k.slice()});
  },
  parseK(text) {             // --attenuation KC,KL,KQ (request/flags.py parse_attenuation): each >= 0, not all 0
    const k = String(text).split(",").map(v => v.trim() === "" ? NaN : Number(v));
    return k.length === 3 && k.every(v => Number.isFinite(v) && v >= 0) && k[0] + k[1] + k[2] > 0 ? k : null;
  },
  // the shadelab render command of the same picture: the flags whose value is not the scene's own and
  // that change the picture by shadelab render's rule (DATA.unchanging_flags, written from
  // request.warnings.flag_findings; the marker off the screen: markerInView), so that it warns of none
  command(st) {
    const s = SCENES[st.scene], same = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);
    const off = new Set(DATA.unchanging_flags[st.scene][`${+st.lighting}${+st.especular}${+(st.light[3] !== 0)}`]);
    if (st.lighting && st.marker !== s.marker && !markerInView(State.scene(st))) off.add("marker");
    const out = ["shadelab render", st.scene];
    const add = (field, differs, ...flag) => { if (differs && !off.has(field)) out.push(...flag); };
    const toggle = (field, value, name) => add(field, value !== s[field], value ? `--${name}` : `--no-${name}`);
    add("size", !same(st.size, [s.width, s.height]), "--size", st.size.join("x"));
    add("shading", st.shading !== s.shading, "--shading", st.shading);
    add("specular_model", st.specular_model !== s.specular_model, "--specular-model", st.specular_model);
    add("light_position", !same(st.light, s.light_position), "--light", st.light.join(","));
    add("shininess", st.brillo !== s.shininess, "--shininess", st.brillo);
    toggle("specular", st.especular, "specular");
    toggle("lighting", st.lighting, "lighting");
    add("angle", st.angle !== s.angle, "--angle", st.angle);
    add("tessellation", !same(st.tessellation, [s.slices, s.stacks]), "--tessellation", st.tessellation.join("x"));
    toggle("axes", st.axes, "axes");
    toggle("marker", st.marker, "marker");
    add("attenuation", !same(st.k, s.attenuation), "--attenuation", st.k.join(","));
    return out.join(" ");
  },
};
