#version 330 core
// GLSL 3.30 core: desktop OpenGL 3.3 and later (Mesa llvmpipe, the gl backend)
