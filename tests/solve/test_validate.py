"""The solver-agnostic validator: each rule on its own, on point graphs and on
grouped graphs (several nodes per point), then against enumeration."""

import numpy as np
import pytest

from oracle import enumerate_trajectories, graph_from_costs, random_graph, random_grouped_graph
from robtest.errors import RobtestError
from robtest.solve import SearchOptions, Solution
from robtest.solve.validate import PathError, SolutionError, check_path, check_solution

N = np.nan


@pytest.fixture
def square():
    """a -> b -> c -> d -> a and b -> a, with costs 1, 2, 3, 4 and 10."""
    return graph_from_costs(
        np.array(
            [
                [N, 1.0, N, N],
                [10.0, N, 2.0, N],
                [N, N, N, 3.0],
                [4.0, N, N, N],
            ]
        )
    )


def test_cost_of_a_valid_path(square):
    assert check_path(square, [0, 1, 2, 3], SearchOptions()) == 6.0
    assert check_path(square, [2], SearchOptions()) == 0.0


def test_loops_allowed_with_more_visits(square):
    options = SearchOptions(max_visits=2)
    assert check_path(square, [1, 0, 1, 2, 3, 0], options) == 10 + 1 + 2 + 3 + 4


@pytest.mark.parametrize(
    "path, options, message",
    [
        ([], SearchOptions(), "empty"),
        ([0, 7], SearchOptions(), "index 7 is not in the graph"),
        ([0, 2], SearchOptions(), r"move 0 \('p0' -> 'p2'\) is not an arc"),
        ([0, 1, 0], SearchOptions(), "'p0' is visited 2 times, more than max_visits = 1"),
        ([0, 1, 0, 1], SearchOptions(max_visits=3), r"move 2 \('p0' -> 'p1'\) is used twice"),
        ([1, 2], SearchOptions(start=0), "starts at 'p1', not at the fixed start 'p0'"),
        ([0, 1], SearchOptions(end=2), "ends at 'p1', not at the fixed end 'p2'"),
        ([0, 1, 2], SearchOptions(min_cost=3.5), "costs 3, less than min_cost = 3.5"),
    ],
)
def test_each_rule_is_checked(square, path, options, message):
    with pytest.raises(PathError, match=message):
        check_path(square, path, options)


def test_min_cost_within_resolution(square):
    # 1e-3 per move: scaled-integer solvers may round each arc by half of it
    assert check_path(square, [0, 1, 2], SearchOptions(min_cost=3.0015)) == 3.0
    with pytest.raises(PathError, match="min_cost"):
        check_path(square, [0, 1, 2], SearchOptions(min_cost=3.0025))


def test_errors_are_robtest_errors():
    assert issubclass(PathError, RobtestError) and issubclass(SolutionError, RobtestError)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("max_visits", [1, 2])
@pytest.mark.parametrize("grouped", [False, True])
def test_accepts_exactly_the_enumerated_trajectories(seed, max_visits, grouped):
    """Random sequences pass check_path iff the enumeration lists them."""
    rng = np.random.default_rng(seed)
    if grouped:
        graph = random_grouped_graph(rng, 3, max_nodes=2, density=0.6, inside=seed % 2 == 0)
    else:
        graph = random_graph(rng, 5, density=0.6)
    start = int(rng.integers(graph.n_points)) if seed % 2 else None
    end = int(rng.integers(graph.n_points)) if seed % 3 == 2 else None
    options = SearchOptions(start=start, end=end, max_visits=max_visits)
    trajectories = dict(
        enumerate_trajectories(graph.cost, start, end, max_visits=max_visits, groups=graph.groups)
    )
    candidates = list(trajectories)
    candidates += [tuple(rng.integers(0, graph.n, size=rng.integers(1, 7))) for _ in range(400)]
    accepted = 0
    for path in candidates:
        path = tuple(int(p) for p in path)
        if path in trajectories:
            assert check_path(graph, path, options) == pytest.approx(trajectories[path], abs=1e-9)
            accepted += 1
        else:
            with pytest.raises(PathError):
                check_path(graph, path, options)
    assert accepted >= len(trajectories)


def solution(status, path=(), cost=None, bound=None):
    return Solution(status=status, path=tuple(path), cost=cost, bound=bound, solver="test")


def test_consistent_solutions_pass(square):
    opts = SearchOptions()
    assert check_solution(square, opts, solution("optimal", [0, 1, 2, 3], 6.0, 6.0)) == 6.0
    assert check_solution(square, opts, solution("feasible", [0, 1, 2, 3], 6.0, 99.0)) == 6.0
    assert check_solution(square, opts, solution("unknown")) is None
    high = SearchOptions(min_cost=50)
    assert check_solution(square, high, solution("infeasible", bound=20.0)) is None


@pytest.mark.parametrize(
    "answer, options, message",
    [
        (solution("best"), SearchOptions(), "status 'best' is none of"),
        (solution("optimal", [0, 1], 1.0, 3.0), SearchOptions(), "bound 3.000000 exceeds the cost"),
        (solution("feasible", [0, 1, 2], 3.0, 2.0), SearchOptions(), "below the path's cost"),
        (solution("feasible", [0, 1, 2], 3.0), SearchOptions(), "without a proved bound"),
        (solution("optimal", [0, 1, 2], 4.0, 4.0), SearchOptions(), "says the path costs 4.0"),
        (solution("optimal", [], None, 0.0), SearchOptions(), "without a path"),
        (solution("infeasible", [0, 1], 1.0), SearchOptions(), "comes with a path"),
        (solution("unknown", [], 3.0), SearchOptions(), "comes with a cost"),
        (solution("infeasible", bound=60.0), SearchOptions(min_cost=50), "does not exclude"),
    ],
)
def test_broken_promises_are_caught(square, answer, options, message):
    with pytest.raises(SolutionError, match=message):
        check_solution(square, options, answer)


@pytest.fixture
def configurations():
    """Point a with nodes a/0, a/1 and point b with node b/0; every move between
    them costs 1 (a/0 <-> a/1 too)."""
    cost = np.ones((3, 3))
    return graph_from_costs(cost, groups=np.array([0, 0, 1]))


def test_a_point_is_visited_once_in_any_of_its_nodes(configurations):
    g = configurations
    assert g.names == ("p0/0", "p0/1", "p1/0") and g.point_names == ("p0", "p1")
    assert check_path(g, [0, 2], SearchOptions()) == 1.0
    assert check_path(g, [1, 2], SearchOptions(start=0, end=1)) == 1.0
    assert check_path(g, [0, 2, 1], SearchOptions(max_visits=2)) == 2.0


@pytest.mark.parametrize(
    "path, options, message",
    [
        ([0, 2, 1], SearchOptions(),
         r"point 'p0' is visited 2 times \(nodes 'p0/0', 'p0/1'\), more than max_visits = 1"),
        ([0, 1], SearchOptions(), r"point 'p0' is visited 2 times"),
        ([2, 0], SearchOptions(start=0), r"starts at 'p1/0' \(point 'p1'\), not at the fixed start 'p0'"),
        ([2, 0], SearchOptions(end=1), r"ends at 'p0/0' \(point 'p0'\), not at the fixed end 'p1'"),
        ([0, 2, 0, 2], SearchOptions(max_visits=3), r"move 2 \('p0/0' \(point 'p0'\) -> 'p1/0'"),
        ([0, 5], SearchOptions(), "node index 5 is not in the graph"),
        ([0, 2], SearchOptions(start=2), "the fixed start 2 is not a point index"),
    ],
)
def test_rules_on_grouped_graphs_name_the_point(configurations, path, options, message):
    with pytest.raises(PathError, match=message):
        check_path(configurations, path, options)


def test_start_equal_end_is_a_closed_loop(square, configurations):
    loop = SearchOptions(start=0, end=0)
    assert check_path(square, [0, 1, 2, 3, 0], loop) == 10.0
    assert check_path(square, [0, 1, 0], loop) == 11.0  # the return is no second visit
    assert check_path(square, [1, 0, 1], SearchOptions(start=1, end=1)) == 11.0
    with pytest.raises(PathError, match="a closed loop needs at least one move"):
        check_path(square, [0], loop)
    with pytest.raises(PathError, match=r"ends at 'p3', not back at its first node 'p0'"):
        check_path(square, [0, 1, 2, 3], loop)
    with pytest.raises(PathError, match="'p0' is visited 2 times"):
        check_path(square, [0, 1, 0, 1, 0], SearchOptions(start=0, end=0, max_visits=1))
    # back to the same node, not to another node of the point
    with pytest.raises(PathError, match=r"not back at its first node 'p0/0' \(point 'p0'\)"):
        check_path(configurations, [0, 2, 1], SearchOptions(start=0, end=0))
    assert check_path(configurations, [1, 2, 1], SearchOptions(start=0, end=0)) == 2.0


def test_solution_path_is_checked(square):
    with pytest.raises(PathError, match="not an arc"):
        check_solution(square, SearchOptions(), solution("optimal", [0, 2], 0.0, 0.0))
