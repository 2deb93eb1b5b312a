"""shadelab: the basic lighting model (Lambert, ambient, distance factor, Phong/Blinn,
Gouraud and Phong shading) rendered headlessly, with the chapter's three OpenGL demos."""

__version__ = "0.1.0"
