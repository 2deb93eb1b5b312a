// shadelab playground: the chapter's three demos in WebGL2, from the glsl/ files inlined in this page.
// The page's script is the files of teach/playground/ joined in the order of playground.JS_FILES, the
// order of the data flow, as shadelab's pipeline runs one named step after another:
//   the include rule (shaders.py) -> the matrices (glmath.py, float32 in Mesa's order) ->
//   gluSphere, the floor, ejes() (geometry.py) -> the paint body replayed (frame.py) ->
//   the uniforms (backends/gl.py) -> one WebGL2 draw per Draw; then the controls, the lighting
//   again for the pixel inspector, the lessons (shadelab exercise check in the page) and the page.
// Every float32 operation is Math.fround of the exact double result, which is what IEEE float32
// arithmetic gives for + - * / and sqrt; so the matrices and vertices are those of the Python side.
"use strict";

const F = Math.fround;
const DATA = JSON.parse(document.getElementById("shadelab-data").textContent);
