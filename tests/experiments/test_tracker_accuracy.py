"""experiments/nav_risk/tracker_accuracy.py: the laser tracker measured against the env's true obstacles."""

from __future__ import annotations

import pytest

from ..zoo_helpers import load_script


def test_tracker_finds_the_obstacles_it_sees(tmp_path):
    ta = load_script("experiments/nav_risk/tracker_accuracy.py")
    m = ta.measure(episodes=1, steps=120, progress=False)
    assert m["tracks"] > 50
    assert 0.0 <= m["false_share"] < 0.3 and m["recall"] > 0.5
    assert m["position_error_median"] < 0.15 and m["velocity_error_median"] < 0.3
    out = tmp_path / "t.md"
    assert ta.main(["--episodes", "1", "--steps", "30", "--obstacle-speed", "0.3", "--out", str(out)]) == 0
    assert "false tracks" in out.read_text()
    with pytest.raises(ValueError, match="radius=0"):
        ta.measure(radius=0)
