"""``robtest bench``: one subcommand per registered benchmark, its options parsed here."""

from __future__ import annotations

import argparse
import json

import pytest

from robtest.bench import paper, search
from robtest.cli import bench as cli_bench
from robtest.cli import build_parser, main


def parse(*argv) -> argparse.Namespace:
    return build_parser("bench").parse_args(["bench", *argv])


def test_every_registered_benchmark_is_a_subcommand_with_its_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in cli_bench.BENCHMARKS:
        assert f"    {name}" in out
    assert parse("reach").bench_run is cli_bench.bench_reach


def test_a_benchmark_is_one_entry_of_the_registry(monkeypatch, capsys):
    seen = []

    def arguments(p):
        p.add_argument("--level", type=int, default=1)

    def run(args):
        seen.append(args.level)
        print("measured")
        return 0

    monkeypatch.setitem(cli_bench.BENCHMARKS, "toy", cli_bench.Benchmark("a toy", arguments, run))
    assert main(["bench", "toy", "--level", "3"]) == 0
    assert seen == [3] and capsys.readouterr().out == "measured\n"


def test_an_unknown_benchmark_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "nonsense"])
    assert exc.value.code == 2
    assert "invalid choice: 'nonsense'" in capsys.readouterr().err


def test_each_benchmark_has_its_own_options(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "reach", "--help"])
    assert exc.value.code == 0
    assert "--baseline-pairs" in capsys.readouterr().out


def test_sizes_and_cutoffs_parse():
    assert cli_bench.sizes("10-13,20, 11") == (10, 11, 12, 13, 20)
    assert cli_bench.cutoffs("5,0.5,20") == (0.5, 5.0, 20.0)


@pytest.mark.parametrize("argv, message", [
    (("paper", "--sizes", "10-x"), "'10-x' is not a size or a range low-high"),
    (("paper", "--sizes", "12-10"), "'12-10' is not a size"),
    (("paper", "--sizes", "1,5"), "every size must be >= 2, got 1"),
    (("paper", "--cutoffs", "0,5"), "expected positive numbers separated by commas, got '0,5'"),
    (("paper", "--cutoffs", "five"), "expected positive numbers"),
    (("paper", "--methods", "dfs,ilp"), "unknown ilp; known: dfs, tco"),
    (("paper", "--runs", "0"), "must be >= 1, got 0"),
    (("paper", "--timeout", "0"), "must be > 0, got 0"),
    (("search", "--sizes", "10,x"), "'x' is not a size"),
    (("search", "--seeds", "0"), "must be >= 1, got 0"),
    (("search", "--time-limit", "0"), "must be > 0"),
    (("search", "--methods", "ours,magic"), "unknown magic; known: ours, plain-8, plain-default, dfs"),
    (("search", "--peer", "magic"), "invalid choice: 'magic' (choose from 'lkh')"),
    (("implicit", "--points", "3"), "--points: must be >= 10, got 3"),
    (("reach", "--zones", "0"), "--zones: must be >= 1, got 0"),
])
def test_bad_options_exit_2_with_the_option_named(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(["bench", *argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_quick_and_explicit_configurations():
    assert cli_bench.search_config(parse("search", "--quick")) == search.QUICK
    assert cli_bench.search_config(parse("search", "--sizes", "10,20", "--seeds", "2", "--time-limit", "3",
                                         "--methods", "ours,dfs")) == search.SearchBenchConfig(
        (10, 20), 2, 3.0, ("ours", "dfs"))
    assert cli_bench.search_config(parse("search", "--quick", "--peer", "lkh", "--peer", "lkh")).peers == ("lkh",)
    assert cli_bench.paper_config(parse("paper", "--quick")) == paper.QUICK
    assert cli_bench.paper_config(parse("paper", "--quick", "--sizes", "10", "--runs", "1")) == \
        paper.PaperConfig(sizes=(10,), runs=1, timeout_s=2.0, cutoffs_s=paper.QUICK.cutoffs_s)


def test_bench_reach_writes_its_figures(tmp_path, capsys):
    out = tmp_path / "reach.json"
    assert main(["bench", "reach", "--points", "30", "--zones", "3", "--baseline-pairs", "20",
                 "--repeat", "1", "--json", str(out)]) == 0
    assert "speed-up" in capsys.readouterr().out
    assert json.loads(out.read_text())["scene"]["points"] == 30


@pytest.mark.slow
def test_bench_paper_prints_table1_and_writes_the_folder(tmp_path, capsys):
    code = main(["bench", "paper", "--quick", "--sizes", "10", "--runs", "1", "-o", str(tmp_path / "out")])
    assert code == 0
    out = capsys.readouterr().out
    assert "| Points |" in out and "3 new runs, 0 reused" in out
    assert (tmp_path / "out" / "runs.json").exists()


@pytest.mark.slow
def test_bench_paper_on_two_workers_then_resumed(tmp_path, capsys):
    pytest.importorskip("distributed")
    argv = ["bench", "paper", "--quick", "--sizes", "10", "--runs", "1", "-j", "2", "-o", str(tmp_path / "out")]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "| Points |" in captured.out and "3 new runs, 0 reused" in captured.out
    assert (tmp_path / "out" / "campaign.sqlite").exists()
    assert main(argv) == 0
    assert "0 new runs, 3 reused" in capsys.readouterr().out


def test_bench_paper_on_workers_without_dask_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    assert main(["bench", "paper", "--quick", "-j", "2", "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "needs dask.distributed" in err and "pip install 'robtest[campaign]'" in err
    assert "Traceback" not in err and not (tmp_path / "out").exists()  # nothing measured, nothing written


def test_bench_paper_runs_on_workers_or_on_a_scheduler_not_both(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "paper", "-j", "2", "--scheduler", "tcp://127.0.0.1:8786"])
    assert exc.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_bench_paper_retry_failed_needs_workers(tmp_path, capsys):
    assert main(["bench", "paper", "--quick", "--retry-failed", "-o", str(tmp_path / "out")]) == 2
    assert "--retry-failed: only with -j or --scheduler" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
