#version 330 core
// 5.3 Gouraud shading: the interpolated vertex intensity is the pixel's colour.
in vec4 v_color;
out vec4 frag_color;

void main() {
    frag_color = v_color;
}
