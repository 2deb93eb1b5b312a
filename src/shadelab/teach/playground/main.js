// for tests and for the curious: the pipeline's steps, callable from the console
window.shadelab = {assemble, mapLog, M, gluSphere, floorQuad, shadowMatrix, buildFrame, uniformValues, State, Renderer,
                   App, Inspector, Lessons, light0Color, uniqueErrors, compileAll() {     // every program in both profiles
                     return ["plain", "exact"].flatMap(p => {
                       const c = Renderer.compile(p, {});
                       for (const b of Object.values(c.built)) Renderer.gl.deleteProgram(b.prog);
                       return c.results;
                     });
                   }};
window.addEventListener("load", () => App.init());
