// The inspector's read-out: the arrows over the picture and the terms of I beside it

function drawArrow(g, a) {
  const [x0, y0] = a.from, [x1, y1] = a.to, dx = x1 - x0, dy = y1 - y0, len = Math.hypot(dx, dy);
  g.strokeStyle = g.fillStyle = a.colour;
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
  if (len > 1) {
    const ux = dx / len, uy = dy / len, s = Math.min(8, len / 2);
    g.beginPath(); g.moveTo(x1, y1);
    g.lineTo(x1 - s * ux + s * 0.5 * uy, y1 - s * uy - s * 0.5 * ux);
    g.lineTo(x1 - s * ux - s * 0.5 * uy, y1 - s * uy + s * 0.5 * ux);
    g.closePath(); g.fill();
  } else { g.beginPath(); g.arc(x0, y0, 4, 0, 2 * Math.PI); g.stroke(); }   // along the line of sight
  g.font = "bold 12px sans-serif";
  g.fillText(a.key, x1 + 4, y1 - 4);
}

function inspectorHTML(r, profile) {
  const f = v => (Math.abs(v) < 5e-5 ? 0 : v).toFixed(4), vec = v => "(" + Array.from(v).slice(0, 3).map(f).join(", ") + ")";
  const b = v => Array.from(v).slice(0, 3).map(x => (x * 255).toFixed(1));
  const esc = s => String(s).replace(/[&<>]/g, c => ({"&": "&amp;", "<": "&lt;", ">": "&gt;"})[c]);
  let h = `<p><b>pixel (${r.x}, ${r.y})</b>: ${esc(r.hit ? r.draw + ", " : "")}${esc(r.what)}</p>`;
  if (profile !== "plain") h += `<p class="hint">the read-out follows the plain profile's equations</p>`;
  if (r.edited) h += `<p class="hint">the read-out is the chapter's equations; the picture is your edited chunks'</p>`;
  if (!r.hit || !r.N) return h + `<p>I = ${b(r.I).join(", ")} (of 255)` +
    (r.rendered ? `; the pixel drawn: ${r.rendered.join(", ")}` : "") + "</p>";
  h += '<div class="row"><table><tr><th>eye space</th><th>x</th><th>y</th><th>z</th></tr>';
  for (const [k, c] of ARROW_KEYS) h += `<tr><th><span class="key" style="background:${c}"></span>${k}</th>${Array.from(r[k]).map(v => `<td>${f(v)}</td>`).join("")}</tr>`;
  h += "</table>";
  const terms = ["<table><tr><th>of 255</th><th>R</th><th>G</th><th>B</th></tr>"];
  for (const k of ["ambient", "diffuse", "specular"]) terms.push(`<tr><th>${k}</th>${b(r[k]).map(v => `<td>${v}</td>`).join("")}</tr>`);
  terms.push(`<tr><th><b>I</b> (clamped)</th>${b(r.I).map(v => `<td><b>${v}</b></td>`).join("")}</tr>`);
  if (r.rendered) terms.push(`<tr><th>the pixel drawn</th>${r.rendered.map(v => `<td>${v}</td>`).join("")}</tr>`);
  h += terms.join("") + "</table></div>";
  h += `<p>N.L = ${f(r.NdotL)} &nbsp; ${r.cosineName} = ${f(r.cosine)} &nbsp; (${r.cosineName})^${r.n} = ${f(r.highlight)} &nbsp; d = ${f(r.d)}</p>`;
  if (r.vertexLights && r.program === "gouraud") {
    h += "<p>Gouraud (5.3): the three vertex intensities, mixed by the weights</p><table><tr><th>vertex</th><th>weight</th><th>R</th><th>G</th><th>B</th></tr>";
    r.vertexLights.forEach((l, j) => { h += `<tr><th>${r.vertices[j]}</th><td>${f(r.weights[j])}</td>${b(l.I).map(v => `<td>${v}</td>`).join("")}</tr>`; });
    h += "</table>";
  }
  if (r.Ninterpolated) h += `<p>Phong (5.4): N interpolated ${vec(r.Ninterpolated)}, length ${f(r.Nlength)}; normalised ${vec(r.N)}</p>`;
  return h;
}
