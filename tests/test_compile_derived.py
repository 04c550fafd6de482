"""`mgc compile` shows the recognition lexicon derived from the methods (seed 000, Section V: the unified formalism)."""
import json

import grammars
from mgc.cli import main


def test_section_V_compile_shows_the_derived_recognition_lexicon(tmp_path, capsys):
    out = tmp_path / "pick_up.json"
    assert main(["compile", str(grammars.path("pick_up.mg")), "-o", str(out)]) == 0
    doc = json.loads(out.read_text(encoding="utf-8"))
    derived = doc["derived_recognition"]
    assert derived["derived"] is True
    assert set(derived["goals"]) == {"pick_up", "grasp"}
    by_action = {}
    for entry in derived["entries"]:
        by_action.setdefault(entry["action"], []).append(entry["category"])
    # CLOSE_FINGERS completes grasp after MOVE_HAND_TO (m_grasp: reach_out < close_fingers).
    assert "grasp(o)\\MOVE_HAND_TO(o)" in by_action["CLOSE_FINGERS"]
    # The lift is anchored on grasp, with GO_TO and SEARCH as an unordered set argument before it.
    assert any("{GO_TO(o), SEARCH(o)}" in c for c in by_action["MOVE_HAND_UP"])
    # The hand-written lexicon of the file is kept alongside, untouched.
    assert doc["recognition"]["derived"] is False
    assert doc["recognition"]["goals"] == ["PickUp"]
