"""A student's variant: the sampled inputs and the scene (light0's position, the shininess) of one
student, drawn from a seed that their id gives, the same on every run and on every machine.

`shadelab exercise grade --variants` checks each student on their own variant; `exercise start
NAME --variant ID` and `exercise check NAME --variant ID` give the student the same one. The seed
is the first 4 bytes of the SHA-256 of the id (hashlib, FIPS 180-4): Python's hash() of a str is
salted per process (PYTHONHASHSEED), so it would differ from run to run.
"""

from __future__ import annotations

import hashlib

import numpy as np

from shadelab.names import name_problem

SHININESS = (8.0, 16.0, 24.0, 48.0, 64.0, 96.0)     # the Brillo slider's range, 0..128 (5.2)


def seed_of(student: str) -> int:
    """The variant seed of a student id (a plain name, shadelab.names), 0 .. 2**32 - 1."""
    return int.from_bytes(hashlib.sha256(f"shadelab variant {student}".encode()).digest()[:4], "big")


def check_id(student: str) -> str:
    """The id itself, refused (ValueError, its reason) unless it is a plain name: the grader
    takes the id from a folder's name, which is one."""
    problem = name_problem(student)
    if problem:
        raise ValueError(problem)
    return student


def scene_changes(seed: int) -> dict:
    """The variant's scene overrides: light0 positional at 4 to 7 units from the origin, above
    the shadow demo's floor (y from 2) and in front of the sphere (z from 1), and a shininess."""
    rng = np.random.default_rng([seed, 5])
    while True:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        p = d * rng.uniform(4.0, 7.0)
        if p[1] >= 2.0 and p[2] >= 1.0:
            break
    light = tuple(float(round(x, 2)) for x in p) + (1.0,)
    return {"light_position": light, "shininess": float(rng.choice(SHININESS))}


def describe(student: str, seed: int) -> str:
    """The one line that names a variant, for the report and the gradebook."""
    ch = scene_changes(seed)
    x, y, z, _ = ch["light_position"]
    return (f"variant of {student} (seed {seed}): the sampled inputs drawn with seed {seed}, light0 at "
            f"({x:g}, {y:g}, {z:g}), shininess {ch['shininess']:g}")
