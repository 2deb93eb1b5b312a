"""The shadow matrix M = (P.L) I - L P^T: points on the plane stay put, other points go
along the ray from the light onto the plane; and its failure modes."""

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from shadelab.maths.geometry import shadow_matrix

coord = st.floats(-10, 10, allow_nan=False)
PLANE = np.array([0.0, 1.0, 0.0, 1.49])           # y = -1.49, the chapter's lifted floor


def project(M, p):
    q = M.astype(np.float64) @ np.append(p, 1.0)
    return q[:3] / q[3]


@given(x=coord, z=coord, light=st.tuples(coord, st.floats(0.5, 20), coord))
def test_points_on_the_plane_map_to_themselves(x, z, light):
    M = shadow_matrix(PLANE, (*light, 1.0))
    p = np.array([x, -1.49, z])
    np.testing.assert_allclose(project(M, p), p, atol=2e-4)


@given(p=st.tuples(coord, st.floats(-1.4, 4), coord), light=st.tuples(coord, st.floats(5, 20), coord))
def test_points_go_along_the_light_ray_onto_the_plane(p, light):
    p, L = np.array(p), np.array(light)
    assume(L[1] - p[1] > 0.5)                     # the point is below the light
    s = project(shadow_matrix(PLANE, (*L, 1.0)), p)
    assert abs(s[1] + 1.49) < 1e-3                # on the plane
    t = (s - L) / np.linalg.norm(s - L)           # and on the ray from L through p
    u = (p - L) / np.linalg.norm(p - L)
    np.testing.assert_allclose(t, u, atol=2e-3)


@given(d=st.tuples(coord, st.floats(0.1, 10), coord), p=st.tuples(coord, st.floats(-1.4, 4), coord))
def test_directional_light_projects_along_its_direction(d, p):
    d, p = np.array(d), np.array(p)
    s = project(shadow_matrix(PLANE, (*d, 0.0)), p)
    assert abs(s[1] + 1.49) < 1e-3
    np.testing.assert_allclose(np.cross(s - p, d), 0, atol=2e-3 * (1 + np.abs(s - p).max()) * np.abs(d).max())


def test_matches_the_formula_and_the_chapter_layout():
    L = np.array([5.0, 5.0, 5.0, 1.0])
    M = shadow_matrix(PLANE, L)
    np.testing.assert_allclose(M, PLANE @ L * np.eye(4) - np.outer(L, PLANE), rtol=1e-6)


def test_light_on_the_plane_collapses_the_shadow():
    M = shadow_matrix(PLANE, (1.0, -1.49, 2.0, 1.0)).astype(np.float64)
    assert np.linalg.matrix_rank(M, tol=1e-4) == 1


def test_light_below_the_plane_puts_the_shadow_behind_w():
    # P.L < 0: every point above the plane gets w' < 0 (clipped or inverted by GL)
    M = shadow_matrix(PLANE, (0.0, -5.0, 0.0, 1.0)).astype(np.float64)
    assert (M @ [0.0, 0.0, 0.0, 1.0])[3] < 0


def test_vertex_above_the_light_is_an_anti_shadow():
    M = shadow_matrix(PLANE, (0.0, 5.0, 0.0, 1.0)).astype(np.float64)
    assert (M @ [0.0, 6.0, 0.0, 1.0])[3] < 0       # w' <= 0: thrown to infinity / behind
