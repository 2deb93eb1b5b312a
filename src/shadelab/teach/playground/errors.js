// The compile errors, one entry per distinct message

const ERROR_LINE = /^(ERROR|WARNING): (.+?):(\d+): (.*)$/;

function uniqueErrors(results) {   // one entry per distinct message, with the programs and stages it came from
  const byText = new Map();
  for (const r of results) {
    if (r.ok) continue;
    for (const raw of r.log.split("\n")) {
      let line = raw.trim(), stage = "";
      const s = /^(vertex|fragment|link): (.*)$/.exec(line);
      if (s) { stage = s[1]; line = s[2].trim(); }
      if (!line || /compilation errors?\.\s+No code generated/i.test(line)) continue;
      line = line.replace(/^(ERROR|WARNING): (.+?) \(edited\):/, "$1: $2:");
      const m = ERROR_LINE.exec(line);
      const e = byText.get(line) || {text: raw.trim().replace(/^(vertex|fragment|link): /, ""), file: m ? m[2] : null,
                                     line: m ? Number(m[3]) : null, message: m ? m[4] : line, where: []};
      e.where.push(r.program + (stage ? " " + stage : ""));
      byText.set(line, e);
    }
  }
  return [...byText.values()];
}
