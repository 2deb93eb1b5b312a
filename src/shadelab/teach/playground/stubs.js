// stubs.bodies and untouched() (shadelab.teach.stubs): a function's body without comments and blank
// space, and the functions of the student's text whose body is still the stub's; a function's first
// line by the pattern of stubs.FUNCTION_HEADER
const FUNCTION_HEADER = new RegExp(DATA.function_header);
function bodies(text) {
  const out = {};
  let current = null;
  for (const line of text.split(/\r\n|\r|\n/)) {
    const m = FUNCTION_HEADER.exec(line);
    if (m) { current = m[2]; out[current] = ""; }
    else if (current !== null) {
      if (line.startsWith("}")) current = null;
      else out[current] += line.split("//")[0].replace(/\s+/g, "");
    }
  }
  return out;
}
function untouched(l, text) {
  const stubbed = bodies(l.stub);
  return Object.entries(bodies(text)).filter(([f, body]) => l.stub_functions.includes(f) && stubbed[f] === body)
    .map(([f]) => f);
}
