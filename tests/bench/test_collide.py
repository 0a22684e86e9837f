"""``robtest bench collide``: a small run whose figures agree with the sampled check."""

import pytest

from robtest.bench.collide import measure, report
from robtest.cli import main


@pytest.mark.slow
def test_the_sweep_never_accepts_a_path_a_sample_blocks():
    figures = measure((12,), 2, 3)
    text = report(figures)
    assert "12 points" in text
    assert "sweep accepts, sampled blocks: 0" in text


@pytest.mark.slow
def test_the_command_writes_its_figures(tmp_path):
    out = tmp_path / "collide.json"
    assert main(["bench", "collide", "--points", "8", "--compare", "1", "--json", str(out)]) == 0
    assert out.stat().st_size > 0
