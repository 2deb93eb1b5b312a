"""The maths below the data path: glmath (Mesa's float32 matrix stack), geometry (gluSphere, the
floor, ejes(), the shadow matrix), lighting (the NumPy twin of glsl/chunks), tessellation (chosen
from the Scene's camera and geometry)."""
