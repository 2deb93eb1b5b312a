"""The user guide's scene file reference is the schema's: every key, its default, its range."""

from __future__ import annotations

import re
from dataclasses import replace

import pytest

from shadelab import scene as S
from shadelab.cli import reference
from shadelab.cli.main import main


def rows() -> dict:
    """{"table.key": (type, default, range)} read from the guide's section, as a reader reads it."""
    out, table = {}, ""
    for line in reference.section(reference.GUIDE.read_text()).splitlines():
        if m := re.match(r"\*\*(?:\[(\w+)\]|top level)\*\*", line):
            table = m.group(1) or ""
        elif m := re.match(r"\| `(\w+)` \| (.*?) \| (.*?) \| (.*?) \|", line):
            out[f"{table}.{m.group(1)}" if table else m.group(1)] = m.group(2), m.group(3), m.group(4)
    return out


def test_the_guide_section_is_the_schema():
    """Run `.venv/bin/python -m shadelab.cli.reference --write` after changing the schema."""
    assert reference.section(reference.GUIDE.read_text()) == reference.reference()


def test_every_schema_key_has_a_row_and_no_row_is_unknown():
    keys = {f"{t}.{k}" if t else k for t, ks in S.SCHEMA.items() for k in ks}
    assert set(rows()) == keys


def test_a_key_added_to_the_schema_without_a_description_is_refused(monkeypatch):
    schema = {**S.SCHEMA, "camera": {**S.SCHEMA["camera"], "roll": S._number("fovy")}}
    monkeypatch.setattr(reference, "SCHEMA", schema)
    with pytest.raises(KeyError, match="camera.roll"):
        reference.reference()


def test_the_documented_defaults_are_the_defaults(tmp_path):
    """A scene written from the page alone, every key at the default the page gives, is the Scene
    a file without those keys makes (floor and shadow on: their tables are present)."""
    lines = ['name = "mine"']
    for path, (_, default, _) in rows().items():
        table, _, key = path.rpartition(".")
        if table == "mesh" or default in ("none", "required", "the file's name"):
            continue
        if f"[{table}]" not in lines and table:
            lines.append(f"[{table}]")
        lines.append(f"{key} = {default}")
    # keys of one table are written together, in the page's order
    (tmp_path / "mine.toml").write_text("\n".join(lines) + "\n")
    written = S.load_scene(str(tmp_path / "mine.toml"))
    (tmp_path / "bare.toml").write_text('name = "mine"\n[floor]\n[shadow]\n')
    bare = S.load_scene(str(tmp_path / "bare.toml"))
    assert replace(written, source="") == replace(bare, source="")
    assert bare == replace(S.Scene(name="mine"), floor=True, shadow=True)


def test_the_default_camera_sentence_is_the_scenes(tmp_path):
    d = S.Scene(name="x")
    text = " ".join(reference.section(reference.GUIDE.read_text()).split())
    assert f"eye [{', '.join(map(str, d.eye))}]" in text and f"fovy {d.fovy}" in text
    assert f"up [{', '.join(map(str, d.up))}]" in text and f"far {d.far}" in text


def test_a_one_table_scene_from_the_page_renders(tmp_path, monkeypatch, capsys):
    """The page says a file with one table is a whole scene, and where its picture goes."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "one.toml").write_text("[sphere]\ncolor = [0.0, 1.0, 0.0]\n")
    assert main(["render", "one.toml", "--backend", "numpy", "--size", "24x24"]) == 0
    assert capsys.readouterr().out == "wrote one.png\n"
    assert (tmp_path / "one.png").stat().st_size > 0
