// Numbers as the checker writes them (Python's %g)

function pyG(v, p) {   // Python's f"{v:.{p}g}"
  if (!Number.isFinite(v)) return Number.isNaN(v) ? "nan" : v > 0 ? "inf" : "-inf";
  if (v === 0) return Object.is(v, -0) ? "-0" : "0";
  const e = Number(v.toExponential(p - 1).split("e")[1]);
  if (e < -4 || e >= p) {
    const [m, x] = v.toExponential(p - 1).split("e");
    const mant = m.includes(".") ? m.replace(/0+$/, "").replace(/\.$/, "") : m;
    return mant + "e" + (x[0] === "-" ? "-" : "+") + x.replace(/^[+-]/, "").padStart(2, "0");
  }
  const t = v.toFixed(Math.max(0, p - 1 - e));
  return t.includes(".") ? t.replace(/0+$/, "").replace(/\.$/, "") : t;
}
function fmt4g(v) {   // samples.number_text for one number
  return Math.abs(v) >= 1e-4 || v === 0 || !Number.isFinite(v) ? pyG(v, 4) : Math.abs(v) < 5e-8 ? "0" : pyG(v, 2);
}
