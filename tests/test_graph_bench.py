"""``robtest bench``: the dispatcher and a small run of ``bench reach``."""

from __future__ import annotations

import json

import pytest

from robtest.cli import main


def test_bench_reach_small_run_reports_agreeing_figures(tmp_path, capsys):
    out = tmp_path / "reach.json"
    args = ["--points", "60", "--zones", "6", "--baseline-pairs", "80", "--repeat", "1"]
    assert main(["bench", "reach", *args, "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "segment-zone tests/s" in text and "speed-up" in text
    f = json.loads(out.read_text())
    assert f["scene"]["pairs"] == 60 * 59 // 2
    assert f["segment_zone_tests"] == f["scene"]["pairs"] * 6
    assert 0 < f["tests_run"] <= f["segment_zone_tests"]
    # the scalar loop and the vectorized build decide every sampled pair alike
    assert f["loop"]["agree"] == f["loop"]["pairs"] > 0
    assert f["loop"]["tests"] == f["loop"]["pairs"] * 6
    assert f["memory"]["traced_peak_mb"] > 0


def test_bench_unknown_name_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "nonsense"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_bench_passes_its_own_options_on(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "reach", "--help"])
    assert exc.value.code == 0
    assert "--baseline-pairs" in capsys.readouterr().out
