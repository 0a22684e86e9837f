"""Stopping a search on request: the watched native call, every solver's
answer after a stop (valid, with its bound, marked interrupted), and a real
SIGINT during CP-SAT in a child process."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from oracle import best_loop_free_cost, random_graph
from robtest.solve.cpsat import PLAIN, solve_cpsat
from robtest.solve.dfs import WORK_PER_SECOND, solve_dfs
from robtest.solve.heuristic import heuristic_path
from robtest.solve.lpbound import lp_bound
from robtest.solve.model import SearchOptions
from robtest.solve.problem import search_problem
from robtest.solve.stopping import call_watching
from robtest.solve.validate import check_path, check_solution, cost_tolerance


def paper_graph(n, seed):
    from robtest.bench.instances import paper_scene
    from robtest.graph.build import build_graph
    from robtest.scene.load import scene_from_dict

    return build_graph(scene_from_dict(paper_scene(n, seed), source="test"))


def stop_at_first_progress():
    """An event and a progress callback that sets it at the first trajectory."""
    stop = threading.Event()

    def on_progress(p):
        if p.cost is not None:
            stop.set()

    return stop, on_progress


def test_a_watched_call_returns_its_value_or_its_error():
    assert call_watching(lambda: 7, threading.Event(), lambda: None) == 7
    assert call_watching(lambda: 7, None, lambda: None) == 7
    with pytest.raises(ZeroDivisionError):
        call_watching(lambda: 1 / 0, threading.Event(), lambda: None)


def test_a_watched_call_is_interrupted_once_the_event_is_set():
    stop, finish = threading.Event(), threading.Event()
    asked = []

    def interrupt():
        asked.append(True)
        finish.set()

    threading.Timer(0.05, stop.set).start()
    assert call_watching(lambda: finish.wait(60), stop, interrupt) is True
    assert asked == [True]


@pytest.mark.slow
def test_cpsat_stopped_during_its_search_returns_its_best_with_a_bound():
    graph = paper_graph(100, 2)
    stop, on_progress = stop_at_first_progress()
    # deterministic: the work done is counted in CP-SAT's own units
    options = SearchOptions(time_limit_s=120.0, deterministic=True, on_progress=on_progress, stop=stop)
    solution = solve_cpsat(graph, options, PLAIN)
    assert solution.interrupted
    assert solution.status in ("feasible", "optimal")
    cost = check_solution(graph, options, solution)
    assert solution.bound >= cost
    assert solution.stats["cpsat_units"] < 0.5 * 0.5 * options.time_limit_s  # well short of its budget


@pytest.mark.parametrize("when", ["before", "after the heuristic"])
def test_cpsat_stopped_early_keeps_what_it_has(when):
    graph = paper_graph(60, 1)
    stop, on_progress = stop_at_first_progress()
    if when == "before":
        stop.set()
    options = SearchOptions(time_limit_s=60.0, on_progress=on_progress, stop=stop)
    solution = solve_cpsat(graph, options)
    assert solution.interrupted
    check_solution(graph, options, solution)
    if when == "before":
        assert solution.status == "unknown" and solution.bound is not None
    else:
        assert solution.status in ("feasible", "optimal") and "cpsat_s" not in solution.stats


def test_cpsat_stopped_on_a_grouped_graph():
    from robtest.bench.grouped import configuration_graph

    graph = configuration_graph(paper_graph(60, 3), seed=3)
    stop, on_progress = stop_at_first_progress()
    options = SearchOptions(time_limit_s=60.0, on_progress=on_progress, stop=stop)
    solution = solve_cpsat(graph, options)
    assert solution.interrupted and solution.status in ("feasible", "optimal")
    check_solution(graph, options, solution)


def test_dfs_stopped_returns_its_best_with_a_bound():
    graph = random_graph(np.random.default_rng(3), 40, 0.8)
    stop, on_progress = stop_at_first_progress()
    options = SearchOptions(time_limit_s=120.0, deterministic=True, on_progress=on_progress, stop=stop)
    solution = solve_dfs(graph, options)
    assert solution.interrupted and solution.status == "feasible"
    cost = check_solution(graph, options, solution)
    assert solution.bound >= cost
    assert solution.stats["moves"] < options.time_limit_s * WORK_PER_SECOND / graph.n / 2


def test_lp_stopped_before_a_round_still_bounds():
    graph = random_graph(np.random.default_rng(1), 9, 0.8)
    stop = threading.Event()
    stop.set()
    lp = lp_bound(search_problem(graph, SearchOptions()), stop=stop)
    assert lp.rounds == 0 and not lp.solved
    assert lp.bound >= best_loop_free_cost(graph.cost) - cost_tolerance(9)


@pytest.mark.slow
def test_lp_interrupted_during_glop_keeps_its_best_round():
    graph = paper_graph(300, 1)
    problem = search_problem(graph, SearchOptions())
    stop = threading.Event()
    threading.Timer(0.05, stop.set).start()
    lp = lp_bound(problem, max_rounds=1000, deterministic=True, stop=stop)
    full = lp_bound(problem, max_rounds=3, deterministic=True)
    assert lp.rounds < 1000
    # valid whatever round it stopped in: never below a path's cost
    path = heuristic_path(problem)
    assert lp.bound >= problem.path_cost(path) and full.bound >= problem.path_cost(path)


def test_heuristic_stopped_returns_a_valid_path():
    graph = paper_graph(120, 2)
    problem = search_problem(graph, SearchOptions())
    stop = threading.Event()
    stop.set()
    early = heuristic_path(problem, stop=stop)
    full = heuristic_path(problem)
    assert check_path(graph, early, SearchOptions()) <= check_path(graph, full, SearchOptions())


CHILD = r"""
import signal, sys, threading, json
from robtest.bench.instances import paper_scene
from robtest.graph.build import build_graph
from robtest.scene.load import scene_from_dict
from robtest.solve.cpsat import PLAIN, solve_cpsat
from robtest.solve.model import SearchOptions
from robtest.solve.validate import check_solution

graph = build_graph(scene_from_dict(paper_scene(150, 2), source="child"))
stop = threading.Event()
signal.signal(signal.SIGINT, lambda *_: stop.set())
def ready(p):
    if p.cost is not None and not ready.told:
        ready.told = True
        print("searching", flush=True)
ready.told = False
options = SearchOptions(time_limit_s=300.0, stop=stop, on_progress=ready)
solution = solve_cpsat(graph, options, PLAIN)
check_solution(graph, options, solution)
print(json.dumps({"status": solution.status, "interrupted": solution.interrupted,
                  "cpsat_status": solution.stats.get("cpsat_status")}), flush=True)
"""


@pytest.mark.slow
def test_sigint_during_cpsat_stops_it_and_keeps_the_answer():
    """CP-SAT must not swallow Ctrl-C: a SIGINT handler that sets ``stop`` ends the search."""
    import json

    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, text=True,
                             env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        assert child.stdout.readline().strip() == "searching"
        time.sleep(0.2)
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=120)  # not 300 s: the signal ended it
    finally:
        child.kill()
    answer = json.loads(out.strip().splitlines()[-1])
    assert child.returncode == 0
    assert answer["interrupted"] and answer["status"] in ("feasible", "optimal")


def _sigint_action() -> int:
    """The address of the handler the kernel runs for SIGINT (0: the default action)."""
    import ctypes

    class Action(ctypes.Structure):
        _fields_ = [("handler", ctypes.c_void_p), ("mask", ctypes.c_ulong * 16), ("flags", ctypes.c_int),
                    ("restorer", ctypes.c_void_p)]

    action = Action()
    assert ctypes.CDLL(None).sigaction(signal.SIGINT, None, ctypes.byref(action)) == 0
    return action.handler or 0


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="sigaction's layout is Linux's")
def test_a_solve_leaves_sigint_to_the_host():
    # CP-SAT's default puts the default action back after a solve: the next Ctrl-C killed robtest
    previous = signal.signal(signal.SIGINT, lambda *_: None)
    try:
        before = _sigint_action()
        solution = solve_cpsat(paper_graph(12, 1), SearchOptions(time_limit_s=5), PLAIN)  # CP-SAT itself
        assert solution.path and _sigint_action() == before != 0
    finally:
        signal.signal(signal.SIGINT, previous)
