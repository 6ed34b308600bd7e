"""``ltlaux house``: shows the built-in house and checks maps of one's own."""

from __future__ import annotations

import json

from ltlaux.cli import main

MAP = "#######\n#@.A.B#\n#######\n"
OBJECTS = """
[[object]]
name = "apple"
letter = "A"
zone = "kitchen"
description = "An apple in the kitchen."

[[object]]
name = "bed"
letter = "B"
zone = "bedroom"
description = "A bed in the bedroom."
"""


def test_builtin_house_json(capsys):
    assert main(["house", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["start"] == [14, 13]
    assert len(data["objects"]) >= 32
    assert set(data["zones"]) == {"kitchen", "bathroom", "living_room", "bedroom"}


def test_own_map_text_and_png(tmp_path, capsys):
    (tmp_path / "m.txt").write_text(MAP)
    (tmp_path / "o.toml").write_text(OBJECTS)
    png = tmp_path / "m.png"
    assert main(["house", "--map", str(tmp_path / "m.txt"), "--objects", str(tmp_path / "o.toml"),
                 "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(MAP)
    assert "7x3 cells, 5 reachable from the start (1, 1), 2 objects in 2 zones" in out
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_bad_map_is_one_line_exit_2(tmp_path, capsys):
    (tmp_path / "m.txt").write_text("#######\n#@.A.B#\n######\n")
    (tmp_path / "o.toml").write_text(OBJECTS)
    assert main(["house", "--map", str(tmp_path / "m.txt"), "--objects", str(tmp_path / "o.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"ltlaux house: error: expected a map row of 7 cells, got 6 at {tmp_path / 'm.txt'}:3:7"
