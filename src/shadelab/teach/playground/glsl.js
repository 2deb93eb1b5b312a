// The include rule (src/shadelab/shaders.py): prelude, stage define, flat #include lists (a chunk
// includes nothing), each chunk once per stage; a path is looked up in the editor's overrides, then
// glsl/exact/ (the exact profile), then glsl/DIALECT/, then glsl/; a path that starts with a layer
// (exact/, es300/) is spliced only where that layer is in force.

const GLSL = {};
for (const el of document.querySelectorAll('script[type="x-shader/x-glsl"]')) GLSL[el.dataset.path] = el.textContent;
const INCLUDE = /^\s*#include\s+"([^"]+)"\s*$/;
const LOG_LINE = /(^|[^\w.:/])0:(\d+)\b/g;

const LAYERS = ["exact", ...DATA.dialects];

function resolve(rel, dialect, profile, overrides) {
  if (overrides && rel in overrides) return [rel + " (edited)", overrides[rel]];
  const inForce = (profile === "exact" ? ["exact"] : []).concat([dialect]);
  const head = rel.split("/")[0];
  if (LAYERS.includes(head) && !inForce.includes(head)) return null;
  for (const layer of inForce.map(x => x + "/").concat([""]))
    if ((layer + rel) in GLSL) return [layer + rel, GLSL[layer + rel]];
  throw new Error("glsl/" + rel + " is missing (included by a shader)");
}

function assemble(name, stage, dialect, profile, overrides) {
  const lines = [], origins = [], files = [], seen = new Set([name]);
  function splice(rel, included) {
    const found = resolve(rel, dialect, profile, overrides);
    if (found === null) return;
    const [label, text] = found;
    files.push(label);
    const src = text.split("\n");
    if (src.length && src[src.length - 1] === "") src.pop();           // Python's splitlines()
    src.forEach((line, k) => {
      const m = INCLUDE.exec(line);
      if (m && included)
        throw new Error(`${label}:${k + 1}: a chunk includes nothing (#include "${m[1]}"): the program names every chunk it uses, in order`);
      if (m) {
        if (!seen.has(m[1])) { seen.add(m[1]); splice(m[1], true); }
      } else { lines.push(line); origins.push([label, k + 1]); }
    });
  }
  if (stage) { splice("preludes/" + dialect + ".glsl", false); splice("preludes/" + stage + ".glsl", false); }
  splice(name, false);
  return {text: lines.join("\n") + "\n", origins, files};
}

function mapLog(log, shader) {
  return log.replace(LOG_LINE, (all, before, n) => {
    const o = shader.origins[Number(n) - 1];
    return before + (o ? o[0] + ":" + o[1] : "?:" + n);
  });
}
