"""``robtest bench collide``: a small run whose figures agree with the sampled check."""

import json

import pytest

from robtest.cli import main


@pytest.mark.slow
def test_the_command_writes_figures_where_the_sweep_never_accepts_what_a_sample_blocks(tmp_path, capsys):
    out = tmp_path / "collide.json"
    assert main(["bench", "collide", "--points", "8", "--compare", "2", "--json", str(out)]) == 0
    assert "8 points" in capsys.readouterr().out
    figures = json.loads(out.read_text())
    compared = figures["compare"]
    assert compared["paths"] == 2 and compared["sweep_accepts_sampled_blocks"] == 0
