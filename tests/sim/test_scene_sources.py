"""Where scenes come from: built-in scene names and the pattern library registry."""

from __future__ import annotations

import pytest

from origami.errors import SceneError
from origami.sim.scene import load_scene


def test_builtin_scene_by_name():
    assert load_scene("main_scene").name == "main_scene"
    with pytest.raises(SceneError, match="built-in scenes: .*main_scene"):
        load_scene("no_such_scene")


def test_library_lookup_uses_the_registry():
    for name in ("get", "LIBRARY", "miura_state"):
        with pytest.raises(SceneError, match="pattern.library: unknown pattern"):
            load_scene({"version": 1, "pattern": {"library": name}})
    sc = load_scene({"version": 1, "pattern": {"library": "miura_ori",
                                               "params": {"m": 2, "n": 1}}})
    assert sc.pattern.num_faces == 2
