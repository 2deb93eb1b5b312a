"""The frame's float32 matrices equal the ones Mesa's fixed-function GL holds, bit for bit:
gluPerspective, gluLookAt, glRotatef, glTranslatef, glMultMatrixf and the light position
that glLightfv stores in eye space."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shadelab.frame import build_frame
from shadelab.maths import geometry, glmath

from helpers import scene


def _gl():
    from shadelab.backends import get_backend
    legacy = get_backend("legacy", "egl")
    legacy.context.make_current()
    from OpenGL import GL, GLU
    return GL, GLU


def _get(GL, which):
    return np.array(GL.glGetFloatv(which), np.float32).reshape(4, 4).T   # column-major -> [row, col]


finite = st.floats(-20, 20, allow_nan=False, width=32)


@settings(max_examples=60)
@given(eye=st.tuples(finite, finite, finite), angle=st.floats(-720, 720, width=32),
       light=st.tuples(finite, finite, finite, st.sampled_from([0.0, 1.0, 2.0])))
def test_modelview_light_and_rotation_match_mesa(eye, angle, light):
    if np.linalg.norm(eye) < 1e-2 or np.linalg.norm(np.cross(eye, (0, 1, 0))) < 1e-2:
        return  # degenerate camera (the scene loader refuses it)
    GL, GLU = _gl()
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    GLU.gluLookAt(*eye, 0, 0, 0, 0, 1, 0)
    view = glmath.look_at(eye, (0, 0, 0), (0, 1, 0))
    np.testing.assert_array_equal(_get(GL, GL.GL_MODELVIEW_MATRIX), view)
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_POSITION, light)
    np.testing.assert_array_equal(np.array(GL.glGetLightfv(GL.GL_LIGHT0, GL.GL_POSITION), np.float32),
                                  glmath.transform_point(view, light))
    GL.glRotatef(angle, 1, 1, 0)
    model = glmath.rotate(view, angle, 1, 1, 0)
    np.testing.assert_array_equal(_get(GL, GL.GL_MODELVIEW_MATRIX), model)
    GL.glPushMatrix()
    GL.glTranslatef(*light[:3])
    np.testing.assert_array_equal(_get(GL, GL.GL_MODELVIEW_MATRIX), glmath.translate(model, *light[:3]))
    GL.glPopMatrix()
    plane = (0.0, 1.0, 0.0, 1.49)
    from shadelab.backends.legacy import myShadowMatrix
    myShadowMatrix(plane, light)                                   # glMultMatrixf, as the listing
    np.testing.assert_array_equal(_get(GL, GL.GL_MODELVIEW_MATRIX),
                                  glmath.mul(model, geometry.shadow_matrix(plane, light)))


@pytest.mark.parametrize("w,h", [(512, 512), (256, 256), (640, 360), (7, 300)])
def test_projection_matches_gluPerspective(w, h):
    GL, GLU = _gl()
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    GLU.gluPerspective(45, w / h, 0.1, 100)
    np.testing.assert_array_equal(_get(GL, GL.GL_PROJECTION_MATRIX), glmath.perspective(45, w / h, 0.1, 100))
    GL.glMatrixMode(GL.GL_MODELVIEW)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, -1, 0), (0, 0, 1), (1, 1, 0), (0.3, -2, 5)])
def test_single_and_general_axis_rotations(axis):
    GL, GLU = _gl()
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    GL.glRotatef(33.3, *axis)
    np.testing.assert_array_equal(_get(GL, GL.GL_MODELVIEW_MATRIX), glmath.rotation(33.3, *axis))


def test_frame_captures_light_before_rotation():
    """iluminacion() runs before glRotatef: the light stays fixed in the world as the model turns."""
    f0 = build_frame(scene("sphere"))
    f1 = build_frame(scene("sphere", angle=40.0))
    np.testing.assert_array_equal(f0.light.position, f1.light.position)
    assert not np.array_equal(f0.draws[0].modelview, f1.draws[0].modelview)
