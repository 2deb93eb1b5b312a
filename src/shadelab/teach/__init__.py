"""Shader snippets for students: the GLSL dialects (`shadelab shaders`), exercises with a checker
(`shadelab exercise`), the chapter's equations mapped to lines (`shadelab explain`, `shadelab
docs`) and a self-contained WebGL2 playground (`shadelab playground`)."""
