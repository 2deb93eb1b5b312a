#version 300 es
// GLSL ES 3.00 (WebGL2): highp in both stages, so that a uniform declared in both links
precision highp float;
precision highp int;
