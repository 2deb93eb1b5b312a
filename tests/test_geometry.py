"""gluSphere's layout, the floor, the axes: pinned against SGI GLU's quad.c and against the
real gluSphere (its vertex stream captured by transform feedback in a compatibility context)."""

import math

import numpy as np
import pytest

from shadelab.maths.geometry import axes_arrowheads, axes_lines, floor_quad, glu_sphere


def test_counts_50x50():
    m = glu_sphere(1.0, 50, 50)
    # two fans of (slices + 2) vertices and (stacks - 2) strips of 2 (slices + 1)
    assert m.positions.shape == (2 * 52 + 48 * 102, 3)
    assert m.indices.shape == (4900, 3)


@pytest.mark.parametrize("slices,stacks", [(3, 2), (8, 5), (50, 50), (17, 33), (100, 7)])
def test_counts_formula(slices, stacks):
    m = glu_sphere(2.0, slices, stacks)
    assert len(m.positions) == 2 * (slices + 2) + (stacks - 2) * 2 * (slices + 1)
    assert len(m.indices) == 2 * slices + (stacks - 2) * 2 * slices


def test_first_vertices_north_pole_then_ring_one_backwards():
    m = glu_sphere(1.0, 50, 50)
    assert m.positions[0].tolist() == [0.0, 0.0, 1.0]          # apex +r on z
    assert m.normals[0].tolist() == [0.0, 0.0, 1.0]
    phi = np.float32(math.pi / 50)
    ring = m.positions[1:52]
    # first ring vertex is i = slices, which repeats i = 0: slice 0 lies along +y
    assert ring[0][0] == 0.0 and ring[0][1] > 0
    np.testing.assert_allclose(ring[0], [0, math.sin(phi), math.cos(phi)], atol=1e-7)
    np.testing.assert_array_equal(ring[0], ring[-1])
    # the top fan runs i = slices .. 0: decreasing theta, x < 0 just after the seam
    assert ring[1][0] < 0


def test_normals_are_unit_and_radial():
    m = glu_sphere(2.5, 50, 50)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=2e-7)
    np.testing.assert_allclose(m.positions / 2.5, m.normals, atol=5e-7)


def test_bottom_apex_normal_has_glus_off_by_one():
    m = glu_sphere(1.0, 50, 50)
    apex = 52                                                   # after the top fan
    assert m.positions[apex].tolist() == [0.0, 0.0, -1.0]
    n = m.normals[apex]
    assert n[0] == 0 and n[2] == -1 and -1e-7 < n[1] < -8e-8   # (0, -8.7e-8, -1)


def test_winding_counter_clockwise_from_outside():
    m = glu_sphere(1.0, 24, 12)
    t = m.positions[m.indices].astype(np.float64)
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    assert np.all(np.einsum("ij,ij->i", n, t.mean(axis=1)) > 0)


def test_last_normal_is_the_last_strip_low_vertex():
    m = glu_sphere(1.0, 50, 50)
    phi = np.float32(48 * math.pi / 50)
    np.testing.assert_allclose(m.last_normal, [0, math.sin(phi), math.cos(phi)], atol=1e-7)


def test_trimesh_view_is_a_closed_sphere():
    tm = glu_sphere(1.0, 50, 50).to_trimesh()
    assert tm.is_winding_consistent
    merged = tm.copy()
    merged.merge_vertices()
    assert merged.is_watertight
    assert merged.volume == pytest.approx(4 / 3 * math.pi, rel=5e-3)
    assert merged.volume < 4 / 3 * math.pi                      # inscribed polyhedron


def test_floor_quad_and_axes_are_the_listings():
    """The shadow demo's quad (-S,H,-S) (S,H,-S) (S,H,S) (-S,H,S): clockwise seen from +y (its
    winding faces down; nothing culls and floor_normal lights it); ejes(): lines from +5 to -5,
    arrowheads 0.3 long and 0.2 wide at +x, +y and -z."""
    f = floor_quad(-1.5, 4.0)
    assert f.positions.tolist() == [[-4, -1.5, -4], [4, -1.5, -4], [4, -1.5, 4], [-4, -1.5, 4]]
    t = f.positions[f.indices]
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    assert np.all(n[:, 1] < 0)
    assert f.normals.tolist() == [[0, 1, 0]] * 4
    a = axes_lines()
    assert a.normals is None and a.primitive == "lines" and len(a.indices) == 3
    ends = a.positions[a.indices]
    assert (ends[:, 0] == -ends[:, 1]).all() and (ends[:, 0].sum(axis=1) == 5).all()   # +5 first
    h = axes_arrowheads()
    assert h.normals is None
    tips = h.positions[h.indices[:, 0]]
    assert tips.tolist() == [[5, 0, 0], [0, 5, 0], [0, 0, -5]]
    base = h.positions[h.indices[:, 1:]]
    assert np.allclose(np.abs(base - tips[:, None]).sum(axis=-1), 0.3 + 0.1, atol=1e-6)   # 0.3 long, 0.1 off
    assert np.allclose(np.linalg.norm(base[:, 0] - base[:, 1], axis=-1), 0.2, atol=1e-6)


def _glu_stream(slices, stacks, radius):
    """The real gluSphere's triangles, as the GL pipeline assembles them, via transform feedback."""
    import ctypes

    from shadelab.backends import get_backend
    legacy = get_backend("legacy", "egl")                  # binds PyOpenGL to EGL first
    legacy.context.make_current()
    from OpenGL import GL, GLU
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, legacy.target(4, 4, False))
    from OpenGL.GL import shaders
    vs = shaders.compileShader(
        "#version 120\nvarying vec3 P; varying vec3 N;\n"
        "void main() { P = gl_Vertex.xyz; N = gl_Normal; gl_Position = vec4(0.0); }",
        GL.GL_VERTEX_SHADER)
    prog = GL.glCreateProgram()
    GL.glAttachShader(prog, vs)
    names = (ctypes.c_char_p * 2)(b"P", b"N")
    GL.glTransformFeedbackVaryings(prog, 2, ctypes.cast(names, ctypes.POINTER(ctypes.POINTER(GL.GLchar))),
                                   GL.GL_INTERLEAVED_ATTRIBS)
    GL.glLinkProgram(prog)
    n_tri = 2 * slices + (stacks - 2) * 2 * slices
    buf = GL.glGenBuffers(1)
    GL.glBindBuffer(GL.GL_TRANSFORM_FEEDBACK_BUFFER, buf)
    GL.glBufferData(GL.GL_TRANSFORM_FEEDBACK_BUFFER, n_tri * 3 * 6 * 4, None, GL.GL_STATIC_READ)
    GL.glBindBufferBase(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, buf)
    GL.glUseProgram(prog)
    GL.glEnable(GL.GL_RASTERIZER_DISCARD)
    GL.glShadeModel(GL.GL_SMOOTH)
    GL.glBeginTransformFeedback(GL.GL_TRIANGLES)
    q = GLU.gluNewQuadric()
    GLU.gluSphere(q, radius, slices, stacks)
    GL.glEndTransformFeedback()
    GL.glDisable(GL.GL_RASTERIZER_DISCARD)
    GL.glUseProgram(0)
    data = GL.glGetBufferSubData(GL.GL_TRANSFORM_FEEDBACK_BUFFER, 0, n_tri * 3 * 6 * 4)
    GLU.gluDeleteQuadric(q)
    GL.glDeleteBuffers(1, [buf])
    GL.glDeleteProgram(prog)
    return np.frombuffer(bytes(data), np.float32).reshape(n_tri, 3, 6)


@pytest.mark.parametrize("slices,stacks,radius", [(50, 50, 1.0), (50, 50, 2.5), (12, 7, 0.1), (5, 9, 3.0)])
def test_matches_the_real_gluSphere_bit_for_bit(slices, stacks, radius):
    """Same triangles, same vertex order in each (so the same quad diagonal and provoking
    vertex), same float32 bits, as Mesa assembles the system GLU's gluSphere."""
    ref = _glu_stream(slices, stacks, radius)
    m = glu_sphere(radius, slices, stacks)
    ours = np.concatenate([m.positions[m.indices], m.normals[m.indices]], axis=2)
    if stacks > slices:
        # GLU reads an uninitialised cache entry for the bottom apex normal; skip that one value
        apex = ours[..., :3] == np.float32(-radius)
        mask = np.zeros(ours.shape, bool)
        mask[..., 3:] = np.all(ours[..., :3] == [0, 0, -radius], axis=-1, keepdims=True)
        ours = np.where(mask, ref, ours)
        assert apex.any()
    np.testing.assert_array_equal(ours, ref)
