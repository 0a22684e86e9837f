"""Maximum-cost trajectory search (the paper's TCO).

Solvers live in a registry by name; each is imported only when used, so
that a DFS run does not pay for loading OR-Tools.
"""

from __future__ import annotations

from importlib import import_module
from typing import Callable

from .model import Progress, SearchOptions, Solution, STATUSES

__all__ = ["SOLVERS", "get_solver", "SearchOptions", "Solution", "Progress", "STATUSES"]

#: name -> "module:function" of a ``solve(graph, options) -> Solution``.
SOLVERS: dict[str, str] = {
    "cpsat": "robtest.solve.cpsat:solve_cpsat",
    "dfs": "robtest.solve.dfs:solve_dfs",
}


def get_solver(name: str) -> Callable:
    """The solver function registered as ``name``; KeyError when unknown."""
    module, _, func = SOLVERS[name].partition(":")
    return getattr(import_module(module), func)
