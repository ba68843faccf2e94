"""Smoke test of benchmarks/throughput.py: a --quick run writes a complete JSON file and table."""

from __future__ import annotations

import json
import math

from ..zoo_helpers import load_script


def _script():
    return load_script("benchmarks/throughput.py")


def is_positive_float(x) -> bool:
    return isinstance(x, float) and math.isfinite(x) and x > 0


def test_quick_run_writes_results(tmp_path, capsys):
    bench = _script()
    out = tmp_path / "t.json"
    result = bench.main(["--quick", "--no-peer", "--out", str(out)])

    assert out.is_file()
    data = json.loads(out.read_text(encoding="utf-8"))
    assert is_positive_float(data["single"]["median"])
    assert len(data["single"]["steps_per_s"]) == 2
    assert all(is_positive_float(x) for x in data["single"]["steps_per_s"])

    assert set(data["vector"]) == {"8"}
    vec = data["vector"]["8"]
    assert vec["num_envs"] == 8
    assert is_positive_float(vec["median"])
    assert all(is_positive_float(x) for x in vec["steps_per_s"])

    assert data["peer"].get("skipped")
    quad = data["quad"]
    assert is_positive_float(quad["median"]) and quad["env_id"] == "QuadDepthAvoid-v0"
    assert 0 < quad["peak_rss_mb"] < 2000 and data["thresholds"]["quad_rss"]["peak_rss_mb"] == quad["peak_rss_mb"]
    assert data["ratio_single_over_peer"] is None
    for key in ("platform", "python", "cpu_count", "numpy", "gymnasium"):
        assert key in data["machine"]
    assert data["argv"] == ["--quick", "--no-peer", "--out", str(out)]
    assert data["timestamp"]

    printed = capsys.readouterr().out
    for table in (printed, data["table"], result["table"]):
        assert "navzoo single" in table
        assert "navzoo vector B=8" in table
        assert "quad single 84x84" in table
        assert "median steps/s" in table
    md = out.with_suffix(".md")
    assert md.is_file() and "navzoo single" in md.read_text(encoding="utf-8")
