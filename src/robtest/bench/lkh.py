"""LKH-3 (through the ``elkai`` package) as a peer in ``robtest bench search``.

Contract: :func:`lkh_path` gives the best free-ended trajectory LKH-3 finds
in a graph of one node per point within a wall-clock limit, as a path
robtest's validator accepts; :func:`available` says whether ``elkai`` is
installed. LKH-3 is for academic and non-commercial use only: it is a peer
in the benchmark, never a dependency (``elkai`` is not in pyproject.toml,
and the benchmark skips the peer with a message when it is absent).

Reduction. A maximum-cost Hamiltonian path with free ends is a minimum-cost
tour through one extra depot node: arc i -> j weighs ``BIG - cost_ij``
(integers at :data:`_SCALE` per cost unit), the depot's arcs 0, and a
missing arc (a move a zone blocks) :data:`_FORBIDDEN` times more. Every
tour has the same number of arcs, so the shortest tour is the costliest
path through every point. A tour that still uses a missing arc is cut
there into chains, and the costliest chain is the answer (LKH cannot leave
points out; with distance costs the best trajectories visit every point).
"""

from __future__ import annotations

import importlib.util
import math
import time

import numpy as np

__all__ = ["available", "lkh_path"]

#: Integer weight units per cost unit (millimetres: 0.01 mm resolution; the
#: rounding moves a 2,000-point path by at most 10 mm of 10^6).
_SCALE = 100
#: A missing arc weighs this many times the largest arc weight.
_FORBIDDEN = 4


def available() -> bool:
    """True when the ``elkai`` package (LKH-3) can be imported."""
    return importlib.util.find_spec("elkai") is not None


def lkh_path(cost: np.ndarray, time_limit_s: float, seed: int = 1) -> tuple[list[int], dict]:
    """The costliest trajectory LKH-3 finds within ``time_limit_s`` of wall clock.

    Parameters
    ----------
    cost : (n, n) float
        Arc costs, NaN off the arcs (one node per point, free ends).
    time_limit_s : float
        Wall-clock seconds from the call, writing the problem included; LKH's
        own ``TOTAL_TIME_LIMIT`` gets what is left (its candidate-set ascent
        runs before it looks at the clock, so very large graphs may overrun).
    seed : int
        LKH's random seed.

    Returns
    -------
    path : list of int
        Node indices in order.
    stats : dict
        ``write_s`` (problem text), ``lkh_s`` (LKH's run), ``chains`` (pieces
        the tour was cut into at missing arcs).
    """
    from elkai import _elkai  # elkai's public API has no time limit

    began = time.perf_counter()
    n = cost.shape[0]
    arcs = np.isfinite(cost)
    value = np.where(arcs, np.rint(np.where(arcs, cost, 0.0) * _SCALE), 0.0).astype(np.int64)
    big = int(value.max()) + 1
    forbidden = _FORBIDDEN * big
    w = np.zeros((n + 1, n + 1), dtype=np.int64)
    w[1:, 1:] = np.where(arcs, big - value, forbidden)
    np.fill_diagonal(w, 0)
    kind = "TSP" if np.array_equal(w, w.T) else "ATSP"
    problem = (
        f"TYPE : {kind}\nDIMENSION : {n + 1}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n"
        + "\n".join(" ".join(map(str, row)) for row in w.tolist()) + "\nEOF\n"
    )
    written = time.perf_counter()
    left = max(time_limit_s - (written - began), 0.1)
    params = f"RUNS = 1000000\nTOTAL_TIME_LIMIT = {left:.3f}\nSEED = {seed}\nTRACE_LEVEL = 0\nPROBLEM_FILE = :stdin:\n"
    tour = [k - 1 for k in _elkai.solve_problem(params, problem)]
    done = time.perf_counter()
    at = tour.index(0)
    order = [v - 1 for v in tour[at + 1:] + tour[:at]]  # the depot's successor first
    chains, chain = [], [order[0]]
    for a, b in zip(order, order[1:]):
        if arcs[a, b]:
            chain.append(b)
        else:
            chains.append(chain)
            chain = [b]
    chains.append(chain)
    best = max(chains, key=lambda c: math.fsum(cost[a, b] for a, b in zip(c, c[1:])))
    return best, {"write_s": round(written - began, 4), "lkh_s": round(done - written, 4), "chains": len(chains)}
