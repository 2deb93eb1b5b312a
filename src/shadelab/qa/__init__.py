"""Judging pictures: how two renders differ, pixel by pixel."""
