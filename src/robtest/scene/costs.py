"""The cost of each move: ``distance``, ``{table: FILE}``, ``{matrix: [[...]]}``, or the arm's.

Contract: :func:`parse_cost` returns ``(kind, cost, arm_cost)`` with ``cost``
an ``(n, n) float`` matrix in the order of the points, the cost of the move
i -> j, NaN where there is no arc and on the diagonal; every cost is finite,
>= 0 and <= :data:`~.limits.MAX_COST`, and so is the sum of all of them (a
bound on every trajectory's cost that the solvers can hold). ``distance`` is
the Euclidean length in mm. A table is directed: a pair absent from it has no
arc. The arm's costs, ``joint_travel`` (``{joint_travel: {weights: [6
numbers]}}``, all 1 by default: degrees of joint travel) and ``time``
(seconds), are given per node-to-node move by the arm when the graph is built
(:mod:`robtest.graph.arm`): ``arm_cost`` is then their
:class:`~robtest.arm.model.ArmCost` and ``cost`` is 0 for every move (no move
is ruled out by the cost), else ``arm_cost`` is None. They need an ``arm:``
section (the scene loader says so where ``cost`` is written).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

import numpy as np

from ..arm.model import ARM_COST_KINDS, JOINTS, ArmCost
from .csvfiles import quoted_cell, read_csv_rows, resolve_file
from .fields import Field, describe, did_you_mean, format_number, unknown_key_message
from .limits import DEFAULT_LIMITS, MAX_COST, ReadLimits

__all__ = ["COST_KINDS", "parse_cost", "distance_cost", "TABLE_COLUMNS", "MAX_JOINT_WEIGHT"]

#: Rows of the distance matrix computed at once (a block's differences: rows x n x 24 bytes).
_DISTANCE_ROWS = 128

#: Header of a cost table.
TABLE_COLUMNS = ("from", "to", "cost")

#: The largest weight of a joint's travel (the sum of all moves' costs must stay within MAX_COST).
MAX_JOINT_WEIGHT = 1e6

CostParser = Callable[[Field, tuple, np.ndarray, "Path | None", ReadLimits], "np.ndarray | ArmCost | None"]


def distance_cost(positions: np.ndarray) -> np.ndarray:
    """Euclidean distances ``(n, n) float`` between ``positions`` ``(n, 3) float``, NaN diagonal.

    Examples
    --------
    >>> float(distance_cost(np.array([[0.0, 0, 0], [3, 4, 0]]))[0, 1])
    5.0
    """
    n = len(positions)
    cost = np.empty((n, n))
    # rows in blocks: the (rows, n, 3) differences stay small whatever n is
    for lo in range(0, n, _DISTANCE_ROWS):
        diff = positions[lo : lo + _DISTANCE_ROWS, None, :] - positions[None, :, :]
        cost[lo : lo + _DISTANCE_ROWS] = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    np.fill_diagonal(cost, np.nan)
    return cost


def cost_from_table(f: Field, names: tuple, positions: np.ndarray, base_dir: Path | None,
                    limits: ReadLimits = DEFAULT_LIMITS):
    """A directed CSV table ``from,to,cost``; absent pairs have no arc."""
    path = resolve_file(f, base_dir)
    if path is None:
        return None
    table = read_csv_rows(f, path, TABLE_COLUMNS, limits=limits)
    if table is None:
        return None
    _, rows = table
    problems = f.problems
    file = str(path)
    index = {name: i for i, name in enumerate(names)}
    n = len(names)
    cost = np.full((n, n), np.nan)
    first_line: dict[tuple[int, int], int] = {}
    ok = True
    for line, row in rows:
        ends = []
        for column in ("from", "to"):
            name = row[column]
            if name not in index:
                hint = did_you_mean(name, names)
                problems.add_in_file(file, line, f"{column}: unknown point {quoted_cell(name)}{hint}")
            ends.append(index.get(name))
        value = _table_cost(row["cost"], lambda m, line=line: problems.add_in_file(file, line, m))
        if None in ends or value is None:
            ok = False
            continue
        i, j = ends
        if i == j:
            problems.add_in_file(file, line, f"a move from {row['from']!r} to itself has no meaning")
            ok = False
            continue
        if (i, j) in first_line:
            problems.add_in_file(
                file, line,
                f"duplicate row {row['from']} -> {row['to']} (first on line {first_line[(i, j)]})",
            )
            ok = False
            continue
        first_line[(i, j)] = line
        cost[i, j] = value
    return cost if ok else None


def cost_from_matrix(f: Field, names: tuple, positions: np.ndarray, base_dir: Path | None,
                     limits: ReadLimits = DEFAULT_LIMITS):
    """An n x n list of lists in the order of the points, null for no arc (and on the diagonal)."""
    n = len(names)
    if not isinstance(f.value, list) or len(f.value) != n:
        f.report(f"must be a list of {n} rows (one per point), got {describe(f.value)}")
        return None
    cost = np.full((n, n), np.nan)
    ok = True
    for i, row in enumerate(f.items()):
        if not isinstance(row.value, list) or len(row.value) != n:
            row.report(f"must be a list of {n} costs (one per point), got {describe(row.value)}")
            ok = False
            continue
        for j, item in enumerate(row.items()):
            if item.value is None:
                continue
            value = item.number(minimum=0, maximum=MAX_COST)
            if value is None:
                ok = False
            elif i == j:
                if value != 0:
                    item.report(
                        f"the diagonal (a move to itself) must be null or 0, got {format_number(value)}"
                    )
                    ok = False
            else:
                cost[i, j] = value
    return cost if ok else None


def cost_joint_travel(f: Field, names: tuple, positions: np.ndarray, base_dir: Path | None,
                      limits: ReadLimits = DEFAULT_LIMITS) -> ArmCost | None:
    """``joint_travel`` or ``{joint_travel: {weights: [w1, ..., w6]}}``: the arm's weighted joint travel."""
    if f.missing or f.value is None:
        return ArmCost("joint_travel")
    if not f.mapping(optional=("weights",)):
        return None
    w = f.at("weights")
    weights = w.vector(JOINTS, default=np.ones(JOINTS))
    if weights is None:
        return None
    for i, value in enumerate(weights):
        if not 0 <= value <= MAX_JOINT_WEIGHT:
            w.at(i).report(f"must be within 0 and {MAX_JOINT_WEIGHT:g}, got {format_number(value)}")
            return None
    if not weights.any():
        w.report("must have a weight > 0 (with every weight 0 every move costs 0)")
        return None
    return ArmCost("joint_travel", tuple(float(v) for v in weights))


def cost_time(f: Field, names: tuple, positions: np.ndarray, base_dir: Path | None,
              limits: ReadLimits = DEFAULT_LIMITS) -> ArmCost | None:
    """``time`` or ``{time: {}}``: each move's duration for the arm, seconds."""
    if f.missing or f.value is None:
        return ArmCost("time")
    if not f.mapping():
        return None
    return ArmCost("time")


#: Cost kinds written as a mapping: ``cost: {KEY: ...}`` -> its reader (the arm's also as a bare name).
COST_KINDS: dict[str, CostParser] = {
    "table": cost_from_table,
    "matrix": cost_from_matrix,
    "joint_travel": cost_joint_travel,
    "time": cost_time,
}


def parse_cost(f: Field, names: tuple, positions: np.ndarray, base_dir: Path | None,
               limits: ReadLimits = DEFAULT_LIMITS):
    """``(kind, cost (n, n) float, arm_cost)``, or ``(kind, None, None)`` after reporting problems."""
    if f.missing or f.value == "distance":
        return "distance", _bounded_total(f, distance_cost(positions)), None
    if isinstance(f.value, str) and f.value in ARM_COST_KINDS:
        kind = f.value
        return _arm_cost(kind, COST_KINDS[kind](f.at(kind), names, positions, base_dir, limits), len(names))
    if isinstance(f.value, dict) and len(f.value) == 1 and next(iter(f.value)) in COST_KINDS:
        kind = next(iter(f.value))
        cost = COST_KINDS[kind](f.at(kind), names, positions, base_dir, limits)
        if kind in ARM_COST_KINDS:
            return _arm_cost(kind, cost, len(names))
        return kind, None if cost is None else _bounded_total(f, cost), None
    if isinstance(f.value, dict) and f.value:
        for key in f.value:
            if key not in COST_KINDS:
                f.at(key).report(unknown_key_message(key, tuple(COST_KINDS)))
        if all(key in COST_KINDS for key in f.value):
            f.report(f"must hold exactly one of {', '.join(COST_KINDS)}")
        return "distance", None, None
    hint = did_you_mean(f.value, ("distance",) + ARM_COST_KINDS) if isinstance(f.value, str) else ""
    f.report(f"must be 'distance', 'joint_travel', 'time', {{table: FILE}} or {{matrix: [[...]]}}, "
             f"got {describe(f.value)}{hint}")
    return "distance", None, None


def _arm_cost(kind: str, spec: ArmCost | None, n: int):
    """An arm's cost: every move has one (0 here; the arm gives it per node-to-node move)."""
    if spec is None:
        return kind, None, None
    cost = np.zeros((n, n))
    np.fill_diagonal(cost, np.nan)
    return kind, cost, spec


def _bounded_total(f: Field, cost: np.ndarray) -> np.ndarray | None:
    """``cost``, or None after reporting that its moves add up to more than MAX_COST."""
    total = 0.0
    for lo in range(0, len(cost), _DISTANCE_ROWS):  # in blocks: no n x n temporary
        total += float(np.nansum(cost[lo : lo + _DISTANCE_ROWS]))
    if total > MAX_COST:
        f.report(
            f"the costs of all moves add up to {total:.4g}, beyond {MAX_COST:g}: the search "
            f"needs every trajectory's cost below {MAX_COST:g} (it counts in steps of 1e-4); "
            "use smaller cost units or fewer points"
        )
        return None
    return cost


def _table_cost(text: str, report) -> float | None:
    try:
        value = float(text)
    except ValueError:
        report(f"cost: must be a number, got {quoted_cell(text)}")
        return None
    if not math.isfinite(value):
        report(f"cost: must be a finite number, got {quoted_cell(text)}")
        return None
    if value < 0:
        report(f"cost: must be >= 0, got {format_number(value)}")
        return None
    if value > MAX_COST:
        report(f"cost: must be <= {MAX_COST:g}, got {format_number(value)}")
        return None
    return value
