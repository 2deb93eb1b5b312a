// The permalink and the download. A link carries the editor's edits in code=: the JSON
// {lesson, edits: {path: text}} compressed (deflate-raw, the Compression Streams standard) and
// written in base64url (RFC 4648 section 5). The download is the file `shadelab exercise check NAME
// DIR` reads as it is: DIR/NAME.glsl.

const LINK_MAX = 8000;            // characters of code= a link carries (RFC 9110 section 4.1: 8000 octets)
const LINK_INFLATED_MAX = 1 << 20; // bytes once inflated: the 1 MiB `exercise check` reads (student_file)

const Link = {
  async encode(lesson, edits) {      // "" where there is no edit
    if (!Object.keys(edits).length) return "";
    const json = new TextEncoder().encode(JSON.stringify({lesson, edits}));
    const stream = new Blob([json]).stream().pipeThrough(new CompressionStream("deflate-raw"));
    const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
    let bin = "";
    for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
    return btoa(bin).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
  },

  // {lesson, edits} from code=, or an Error saying what is wrong with it (one line)
  async decode(code) {
    if (!/^[A-Za-z0-9_-]+$/.test(code) || code.length % 4 === 1) throw new Error("not base64url");
    const bin = atob(code.replace(/-/g, "+").replace(/_/g, "/") + "=".repeat((4 - code.length % 4) % 4));
    const stream = new Blob([Uint8Array.from(bin, c => c.charCodeAt(0))]).stream()
      .pipeThrough(new DecompressionStream("deflate-raw"));
    const reader = stream.getReader(), parts = [];
    let size = 0;
    try {
      for (;;) {
        const {done, value} = await reader.read();
        if (done) break;
        size += value.length;
        if (size > LINK_INFLATED_MAX) { reader.cancel(); throw new Error(`over ${LINK_INFLATED_MAX} bytes once inflated`); }
        parts.push(value);
      }
    } catch (e) {
      throw new Error(/once inflated/.test(e.message) ? e.message : "not deflate-raw data");
    }
    const all = new Uint8Array(size);
    parts.reduce((at, p) => { all.set(p, at); return at + p.length; }, 0);
    let data;
    try { data = JSON.parse(new TextDecoder("utf-8", {fatal: true}).decode(all)); }
    catch (e) { throw new Error("not the JSON of the page's edits"); }
    if (!data || typeof data !== "object" || typeof data.edits !== "object" || data.edits === null ||
        Array.isArray(data.edits) || !(data.lesson === null || typeof data.lesson === "string"))
      throw new Error("not the JSON of the page's edits");
    for (const [path, text] of Object.entries(data.edits)) {
      if (!Object.prototype.hasOwnProperty.call(GLSL, path)) throw new Error(`no file ${JSON.stringify(path.slice(0, 80))} in glsl/`);
      if (typeof text !== "string") throw new Error(`${path}: not text`);
    }
    return data;
  },

  // the file the download saves: a lesson's chunk as NAME.glsl (`exercise check NAME DIR` reads
  // DIR/NAME.glsl), else the file in the editor under its own name
  file(app) {
    if (app.lesson) return {name: app.lesson.name + ".glsl", text: app.overrides[app.lesson.chunk] ?? app.lesson.stub};
    const path = app.$("chunk").value;
    return {name: path.split("/").pop(), text: app.overrides[path] ?? GLSL[path]};
  },

  save(name, text) {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([text], {type: "text/plain"}));
    a.download = name;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  },
};
