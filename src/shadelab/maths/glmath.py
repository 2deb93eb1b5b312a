"""The GL matrix stack, computed the way Mesa and GLU compute it.

Fixed-function GL keeps every matrix in float32 and multiplies in a fixed order
(Mesa src/mesa/math/m_matrix.c matmul4, _math_matrix_rotate, _math_matrix_translate;
GLU src/libutil/project.c gluPerspective, gluLookAt). Reproducing that order here, once,
lets every backend start from the same float32 matrices the chapter's program had.

Matrices are numpy (4, 4) float32 arrays indexed [row, col] (GL stores them column-major).
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Sequence
from ctypes.util import find_library

import numpy as np


# Mesa calls the C library's sinf/cosf, which are not always the correctly rounded value;
# calling the same functions keeps glRotatef's matrix bit-identical.
def _load_libm() -> ctypes.CDLL:
    try:
        return ctypes.CDLL("libm.so.6")           # glibc's, by its soname: no ldconfig run
    except OSError:
        return ctypes.CDLL(find_library("m"))   # runs ldconfig: only where the soname fails


_libm = _load_libm()
for _fn in (_libm.sinf, _libm.cosf):
    _fn.argtypes, _fn.restype = [ctypes.c_float], ctypes.c_float

f32 = np.float32


# the view volume -w <= x, y, z <= w as six planes: dot(plane, clip) >= 0 inside (Mesa's order)
CLIP_PLANES = np.array([[-1, 0, 0, 1], [1, 0, 0, 1],      # right, left:   -w <= x <= w
                        [0, -1, 0, 1], [0, 1, 0, 1],      # top, bottom:   -w <= y <= w
                        [0, 0, 1, 1], [0, 0, -1, 1]],     # near, far:     -w <= z <= w
                       np.float32)

def identity() -> np.ndarray:
    return np.eye(4, dtype=np.float32)


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b in float32 with Mesa's matmul4 summation order: ((a0 b0 + a1 b1) + a2 b2) + a3 b3."""
    a = np.asarray(a, np.float32)
    b = np.asarray(b, np.float32)
    p = a[:, 0:1] * b[0:1, :]
    p = p + a[:, 1:2] * b[1:2, :]
    p = p + a[:, 2:3] * b[2:3, :]
    p = p + a[:, 3:4] * b[3:4, :]
    return p.astype(np.float32)


def perspective(fovy: float, aspect: float, z_near: float, z_far: float) -> np.ndarray:
    """gluPerspective: built in double by GLU, stored as float by glMultMatrixd."""
    radians = fovy / 2 * math.pi / 180
    delta_z = z_far - z_near
    sine = math.sin(radians)
    cotangent = math.cos(radians) / sine
    m = np.zeros((4, 4))
    m[0, 0] = cotangent / aspect
    m[1, 1] = cotangent
    m[2, 2] = -(z_far + z_near) / delta_z
    m[3, 2] = -1.0
    m[2, 3] = -2 * z_near * z_far / delta_z
    return m.astype(np.float32)


def _normalize_f32(v: np.ndarray) -> np.ndarray:
    # GLU's normalize(): float sum of squares, sqrt in double, float divides.
    s = f32(f32(v[0] * v[0]) + f32(v[1] * v[1]))
    s = f32(s + f32(v[2] * v[2]))
    r = f32(math.sqrt(float(s)))
    if r == 0:
        return v
    return np.array([v[0] / r, v[1] / r, v[2] / r], dtype=np.float32)


def _cross_f32(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([
        f32(a[1] * b[2]) - f32(a[2] * b[1]),
        f32(a[2] * b[0]) - f32(a[0] * b[2]),
        f32(a[0] * b[1]) - f32(a[1] * b[0]),
    ], dtype=np.float32)


def look_at(eye: Sequence[float], center: Sequence[float], up: Sequence[float]) -> np.ndarray:
    """gluLookAt: float vectors, glMultMatrixf, then glTranslated(-eye)."""
    forward = np.array([f32(center[i] - eye[i]) for i in range(3)], dtype=np.float32)
    upv = np.array(up, dtype=np.float32)
    forward = _normalize_f32(forward)
    side = _normalize_f32(_cross_f32(forward, upv))
    upv = _cross_f32(side, forward)
    m = identity()
    m[0, :3] = side
    m[1, :3] = upv
    m[2, :3] = -forward
    return translate(m, -eye[0], -eye[1], -eye[2])


def translate(m: np.ndarray, x: float, y: float, z: float) -> np.ndarray:
    """glTranslatef: _math_matrix_translate, column 3 updated in float."""
    m = np.array(m, dtype=np.float32)
    x, y, z = f32(x), f32(y), f32(z)
    col = m[:, 0] * x + m[:, 1] * y
    col = col + m[:, 2] * z
    m[:, 3] = col + m[:, 3]
    return m


def rotation(angle: float, x: float, y: float, z: float) -> np.ndarray:
    """The matrix glRotatef(angle, x, y, z) multiplies on (Mesa _math_matrix_rotate)."""
    angle, x, y, z = f32(angle), f32(x), f32(y), f32(z)
    radians = float(angle) * math.pi / 180.0   # s = sinf(angle * M_PI / 180.0): libm's sinf
    s, c = f32(_libm.sinf(radians)), f32(_libm.cosf(radians))
    m = identity()
    nonzero = [v != 0 for v in (x, y, z)]
    if sum(nonzero) == 1:  # Mesa's optimised single-axis cases
        if nonzero[2]:
            if z < 0:
                s = -s
            m[0, 0] = c; m[1, 1] = c; m[0, 1] = -s; m[1, 0] = s
        elif nonzero[1]:
            if y < 0:
                s = -s
            m[0, 0] = c; m[2, 2] = c; m[0, 2] = s; m[2, 0] = -s
        else:
            if x < 0:
                s = -s
            m[1, 1] = c; m[2, 2] = c; m[1, 2] = -s; m[2, 1] = s
        return m
    mag = f32(np.sqrt(f32(f32(f32(x * x) + f32(y * y)) + f32(z * z))))
    if mag <= f32(1.0e-4):
        return m
    x, y, z = f32(x / mag), f32(y / mag), f32(z / mag)
    xx, yy, zz = f32(x * x), f32(y * y), f32(z * z)
    xy, yz, zx = f32(x * y), f32(y * z), f32(z * x)
    xs, ys, zs = f32(x * s), f32(y * s), f32(z * s)
    one_c = f32(f32(1.0) - c)
    m[0, 0] = f32(one_c * xx) + c
    m[0, 1] = f32(one_c * xy) - zs
    m[0, 2] = f32(one_c * zx) + ys
    m[1, 0] = f32(one_c * xy) + zs
    m[1, 1] = f32(one_c * yy) + c
    m[1, 2] = f32(one_c * yz) - xs
    m[2, 0] = f32(one_c * zx) - ys
    m[2, 1] = f32(one_c * yz) + xs
    m[2, 2] = f32(one_c * zz) + c
    return m


def rotate(m: np.ndarray, angle: float, x: float, y: float, z: float) -> np.ndarray:
    return mul(m, rotation(angle, x, y, z))


def is_rotation(modelview: np.ndarray) -> bool:
    """Mesa's matrix analysis (m_matrix.c analyse_from_scratch): is the upper 3x3 a rotation,
    orthonormal within 1e-6? Then the matrix preserves lengths and its inverse is a transpose."""
    c = np.asarray(modelview, np.float32)[:3, :3].T.astype(np.float64)   # columns m, m+4, m+8
    lengths = (c * c).sum(axis=1)
    return bool(abs(lengths[0] - lengths[1]) < 1e-6 and abs(lengths[0] - lengths[2]) < 1e-6
                and abs(lengths[0] - 1) < 1e-6 and abs(c[0] @ c[1]) < 1e-6
                and np.sum((cross3(c[0], c[1]) - c[2]) ** 2) < 1e-12)


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors, as np.cross computes it (a1 b2 - a2 b1, ...), without its
    general-shape machinery."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def normal_matrix(modelview: np.ndarray) -> np.ndarray:
    """The inverse transpose of the modelview's upper 3x3 (GL 2.1 section 2.11.3), as Mesa
    forms it: for a rotation the inverse is the transpose, so the normal matrix is the upper
    3x3 itself, bit for bit; otherwise a general inverse. No renormalisation."""
    m = np.asarray(modelview, np.float32)[:3, :3]
    if is_rotation(modelview):
        return m.copy()
    return np.linalg.inv(m.astype(np.float64)).T.astype(np.float32)


def to_object_direction(modelview: np.ndarray, v: np.ndarray | tuple) -> np.ndarray:
    """An eye-space direction taken back to object space by the (rotation) modelview's inverse,
    TRANSFORM_POINT(inv, (v, 0)) with inv's upper 3x3 the transpose."""
    inv = np.asarray(modelview, np.float32)[:3, :3].T
    v = np.asarray(v, np.float32)[:3]
    return (((inv[:, 0] * v[0]) + inv[:, 1] * v[1]) + inv[:, 2] * v[2]).astype(np.float32)


def normalize3(v: np.ndarray | tuple) -> np.ndarray:
    """NORMALIZE_3FV (Mesa macros.h): float length squared, 1.0f / sqrtf, three multiplies."""
    v = np.asarray(v, np.float32)[:3]
    length2 = f32(f32(f32(v[0] * v[0]) + f32(v[1] * v[1])) + f32(v[2] * v[2]))
    if length2 == 0:
        return v.copy()
    inv = f32(f32(1.0) / f32(math.sqrt(float(length2))))
    return (v * inv).astype(np.float32)


def infinite_half_vector(direction: np.ndarray | tuple, eye_z: np.ndarray | tuple = (0.0, 0.0, 1.0)) -> np.ndarray:
    """STATE_LIGHT_HALF_VECTOR: normalize(normalize(light) + eye z), on the CPU; eye z is
    (0, 0, 1), or its object-space image when GL lights in object space."""
    p = normalize3(direction)
    return normalize3(p + np.asarray(eye_z, np.float32))


def transform_point(m: np.ndarray, p: np.ndarray | tuple) -> np.ndarray:
    """m @ p for a homogeneous point, float32, Mesa's order (TRANSFORM_POINT)."""
    p = np.asarray(p, np.float32)
    return (((m[:, 0] * p[0] + m[:, 1] * p[1]) + m[:, 2] * p[2]) + m[:, 3] * p[3]).astype(np.float32)
