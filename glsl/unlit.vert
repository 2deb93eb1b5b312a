// Lighting disabled: the current colour passes through unlit (glDisable(GL_LIGHTING)).
uniform mat4 MVP;
uniform vec4 color;
in vec3 in_P;
out vec4 v_color;

void main() {
    v_color = color;
    gl_Position = MVP * vec4(in_P, 1.0);
}
