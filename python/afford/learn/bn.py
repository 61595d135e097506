"""Seed 001's affordance network: Bayesian-network structure learning (section IV-D).

The score is eq. 5, BIC: ``eta(G | D) = I(G | D) - s(N) |G|`` with the log-likelihood
``I = sum_i sum_j sum_k N_ijk log(N_ijk / N_ij)`` (natural log, ``0 log 0 = 0``), the
penalty ``s(N) = log(N) / 2`` and the network complexity ``|G| = sum_i q_i (r_i - 1)``
(``r_i`` states of variable ``i``, ``q_i`` the product of its parents' state counts). That
is pgmpy 1.1's ``BIC`` ("bic-d") exactly; a variable's states are the sorted values seen in
the data, as pgmpy takes them.

**A cached decomposable score.** BIC is a sum of one term per family (child, parent set).
With ``H(S) = sum_c n_c log n_c`` over the observed joint configurations ``c`` of a variable
set ``S``, a family's log-likelihood is ``H(Pa + child) - H(Pa)``; :class:`BicScorer` counts
each set's configurations once (``H`` cached by set) and each family's score once (cached by
(child, parent set)), so no move of either search recounts the data twice.

**Hill climbing** (section IV-D2) starts from the empty graph and, at each step, applies the
single-edge addition, removal or reversal (keeping the graph acyclic and within
``max_indegree``) that increases the score most; it stops when no move increases it by more
than ``epsilon`` (pgmpy's rule, 1e-4 by default). Ties go to the first move in the order:
additions, removals, reversals, each by (child, parent) index.

**Simulated annealing** (``search="hc+sa"``) starts from the hill-climbed graph:

* *move proposal*: an ordered pair of distinct variables ``(u, v)`` uniformly at random; with
  no edge between them the move adds ``u -> v``; with an edge, it removes that edge or
  reverses it, each with probability 1/2. Moves that would make a cycle or exceed
  ``max_indegree`` are rejected (and count as steps);
* *acceptance*: Metropolis, ``min(1, exp(delta / T))`` for a score change ``delta`` (nats);
* *temperature schedule*: geometric from ``t0`` to ``t_end`` over the ``sa_steps`` steps,
  ``T_k = t0 (t_end / t0) ** (k / (sa_steps - 1))``. By default ``t0`` is White's rule: the
  median cost of the single-edge additions and removals that lower the hill-climbed graph's
  score, over ``ln 2``, so that a typical worsening move is accepted with probability 1/2 at
  the start (a fixed ``t0`` would be too cold for large data and too hot for small: score
  changes grow with ``N``); ``t_end = t0 / 1000``;
* *stop rule*: after ``sa_steps`` proposals (default ``200 x`` the number of variables). The
  best graph seen and the chain's last graph are then each hill-climbed again (a last greedy
  polish) and the better one is kept, so the annealed score is never below the hill-climbed
  one.

Randomness is numpy's PCG64 from ``seed``: the same data, parameters and seed give the same
network.

**Parameters** of the returned network are fitted (``fit=True``, the default) by pgmpy's
BDeu estimator with an equivalent sample size of 1 (a Dirichlet prior that keeps held-out
log-likelihoods finite where maximum likelihood gives zero probabilities), or left out
(``fit=False``: structure only).

Networks are saved pickle-free by :func:`save_network` (pgmpy's XMLBIF writer, plus a
``model.json`` that records the original state names) and read back by
:func:`afford.learn.load`.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from afford import _validate
from afford.exceptions import InvalidParameterError

if TYPE_CHECKING:
    import pandas as pd
    from pgmpy.models import DiscreteBayesianNetwork

__all__ = [
    "MODEL_FORMAT",
    "SEARCHES",
    "BicScorer",
    "StructureResult",
    "WeightedQuery",
    "CrossValidation",
    "bic_score",
    "cross_validate",
    "fold_indices",
    "learn_structure",
    "query",
    "query_weighted",
    "save_network",
    "search_structure",
]

MODEL_FORMAT = "afford.bayesian_network"
"""``format`` of a :func:`save_network` directory's ``model.json``."""
MODEL_FORMAT_VERSION = 1

SEARCHES = ("hc", "hc+sa")
"""The structure searches :func:`learn_structure` knows."""

_NETWORK_FILE = "network.xml"
# Above this many possible joint configurations the codes are renumbered to the observed ones
# (np.unique) so that bincount's table stays small.
_MAX_DENSE_CONFIGS = 1 << 16


@dataclass(frozen=True)
class _Encoded:
    """A data frame as integer codes: ``codes[:, i]`` indexes ``states[i]``."""

    names: list[Any]
    codes: NDArray[np.int64]
    states: list[list[Any]]


def _encode(data: Any, parameter: str = "data") -> _Encoded:
    """Checks ``data`` (a DataFrame of discrete columns, no missing values) and codes it.

    Raises
    ------
    afford.InvalidTypeError
        ``data`` is not a pandas DataFrame.
    afford.InvalidParameterError
        Empty, duplicate column names, a float / datetime / other non-discrete column, missing
        values, or values that cannot be ordered.
    """
    import pandas as pd

    if not isinstance(data, pd.DataFrame):
        raise _validate.type_error(parameter, data, "a pandas DataFrame of discrete columns")
    if data.shape[0] == 0 or data.shape[1] == 0:
        raise InvalidParameterError(f"invalid {parameter}: empty DataFrame of shape {data.shape}")
    names = list(data.columns)
    if len(set(names)) != len(names):
        raise InvalidParameterError(f"invalid {parameter}: duplicate column names in {names!r}")
    codes = np.empty((data.shape[0], len(names)), dtype=np.int64)
    states: list[list[Any]] = []
    for i, (name, column) in enumerate(data.items()):
        dtype = column.dtype
        if isinstance(dtype, pd.CategoricalDtype):
            observed = _encode_categorical(column.array, codes[:, i], parameter, name)
            states.append(observed)
            continue
        discrete = (pd.api.types.is_bool_dtype(dtype) or pd.api.types.is_integer_dtype(dtype)
                    or pd.api.types.is_string_dtype(dtype) or pd.api.types.is_object_dtype(dtype))
        if not discrete:
            raise InvalidParameterError(
                f"invalid {parameter}: column {name!r} has dtype {dtype}, not discrete "
                "(integers, booleans, strings or categories)"
            )
        # numpy integer and bool columns cannot hold missing values.
        if (not isinstance(dtype, np.dtype) or dtype.kind == "O") and column.isna().any():
            raise InvalidParameterError(f"invalid {parameter}: column {name!r} has missing values")
        values = column.to_numpy()
        if values.dtype == object and any(isinstance(v, (float, np.floating)) for v in values):
            raise InvalidParameterError(f"invalid {parameter}: column {name!r} holds floats, which are not discrete")
        try:
            uniques, inverse = np.unique(values, return_inverse=True)
        except TypeError:
            raise InvalidParameterError(f"invalid {parameter}: column {name!r} mixes values that cannot be ordered") from None
        codes[:, i] = inverse.reshape(-1)
        observed = uniques.tolist()
        states.append(observed)
    return _Encoded(names, codes, states)


def _encode_categorical(values: Any, out: NDArray[np.int64], parameter: str, name: Any) -> list[Any]:
    """Writes a pandas Categorical's codes into ``out``, renumbered so that the categories in use
    are in sorted order (pgmpy's state names); returns those categories."""
    category_codes = np.asarray(values.codes)
    if (category_codes < 0).any():
        raise InvalidParameterError(f"invalid {parameter}: column {name!r} has missing values")
    used = np.unique(category_codes)
    all_labels = values.categories.tolist()
    labels = [all_labels[u] for u in used.tolist()]
    if any(isinstance(label, (float, np.floating)) for label in labels):
        raise InvalidParameterError(f"invalid {parameter}: column {name!r} holds floats, which are not discrete")
    try:
        order = sorted(range(len(labels)), key=labels.__getitem__)
    except TypeError:
        raise InvalidParameterError(f"invalid {parameter}: column {name!r} mixes values that cannot be ordered") from None
    lookup = np.zeros(len(all_labels), dtype=np.int64)
    lookup[used[order]] = np.arange(len(order))
    out[:] = lookup[category_codes]
    return [labels[k] for k in order]


class BicScorer:
    """The cached decomposable BIC (eq. 5) of one coded data set.

    Parameters
    ----------
    codes : (N, n) int array
        ``codes[r, i]`` is row ``r``'s state index of variable ``i``, in ``[0, cardinalities[i])``.
    cardinalities : sequence of int
        The number of states of each variable (``r_i``).

    Notes
    -----
    Parent sets are bit masks (bit ``j`` set: variable ``j`` is a parent). ``local(i, mask)``
    is cached by ``(i, mask)``, the configuration entropy sums ``H`` by variable set.
    ``n_counted`` counts the variable sets whose configurations were counted (the data
    passes).
    """

    def __init__(self, codes: NDArray[np.int64], cardinalities: Sequence[int]) -> None:
        self.n_rows = int(codes.shape[0])
        self.n_vars = int(codes.shape[1])
        self.cardinalities = [int(c) for c in cardinalities]
        # _table[i] is column i (rows contiguous); _columns its rows as separate arrays.
        self._table = np.ascontiguousarray(codes.T, dtype=np.int64)
        self._columns = list(self._table)
        counts = np.arange(self.n_rows + 1, dtype=np.float64)
        # n log n for every possible count, 0 log 0 = 0.
        self._nlogn = np.zeros(self.n_rows + 1)
        np.multiply(counts[1:], np.log(counts[1:]), out=self._nlogn[1:])
        self.penalty = 0.5 * math.log(self.n_rows)
        self._joint: dict[int, float] = {0: float(self._nlogn[self.n_rows])}
        self._local: dict[tuple[int, int], float] = {}
        self._configs: dict[int, int] = {}  # parent set -> q, its number of configurations
        self.n_counted = 0

    def joint(self, mask: int) -> float:
        """``H(S) = sum_c n_c log n_c`` over the observed joint configurations of the set ``mask``."""
        cached = self._joint.get(mask)
        if cached is not None:
            return cached
        code, _ = self._code(mask)
        value = float(self._nlogn[np.bincount(code, minlength=0)].sum())
        self._joint[mask] = value
        self.n_counted += 1
        return value

    def _code(self, mask: int) -> tuple[NDArray[np.int64], int]:
        """Each row's joint configuration index of the set ``mask`` and the number of indices."""
        if mask == 0:
            return np.zeros(self.n_rows, dtype=np.int64), 1
        low = mask & -mask
        first = low.bit_length() - 1
        code, size = self._columns[first], self.cardinalities[first]
        rest = mask ^ low
        while rest:  # the members in increasing index order
            low = rest & -rest
            v = low.bit_length() - 1
            rest ^= low
            if size * self.cardinalities[v] > _MAX_DENSE_CONFIGS:
                uniques, code = np.unique(code, return_inverse=True)
                size = len(uniques)
            code = code * self.cardinalities[v] + self._columns[v]
            size *= self.cardinalities[v]
        return code, size

    def _extend(self, base: int, extras: list[int]) -> None:
        """Caches ``H(base + {j})`` for every ``j`` in ``extras`` in one counting pass: the
        configurations of all the sets are numbered into one table, counted by one bincount and
        summed per set."""
        code, size = self._code(base)
        card_list = [self.cardinalities[j] for j in extras]
        total = size * sum(card_list)
        if len(extras) < 2 or total > _MAX_DENSE_CONFIGS:
            for j in extras:
                self.joint(base | 1 << j)
            return
        start_list = [0]
        for card in card_list[:-1]:
            start_list.append(start_list[-1] + size * card)
        cards = np.array(card_list, dtype=np.int64)
        starts = np.array(start_list, dtype=np.int64)
        table = self._table[extras] + (cards[:, None] * code[None, :] + starts[:, None])
        counts = np.bincount(table.reshape(-1), minlength=total)
        sums = np.add.reduceat(self._nlogn[counts], starts)
        for j, value in zip(extras, sums.tolist()):
            self._joint[base | 1 << j] = value
        self.n_counted += len(extras)

    def prefetch(self, child: int, parents: int) -> None:
        """Counts, in a few passes, every set that the families (``child``, ``parents`` with one
        variable added or removed) need: what a hill-climbing step scores next."""
        extras = [j for j in range(self.n_vars) if j != child and not parents >> j & 1]
        for base in (parents, parents | 1 << child):
            missing = [j for j in extras if base | 1 << j not in self._joint]
            if missing:
                self._extend(base, missing)

    def local(self, child: int, parents: int) -> float:
        """The BIC term of family (``child``, parent set ``parents``): its log-likelihood
        ``H(parents + child) - H(parents)`` minus ``log(N) / 2 * q (r - 1)``."""
        key = (child, parents)
        cached = self._local.get(key)
        if cached is not None:
            return cached
        q = self._configs.get(parents)
        if q is None:
            q = math.prod(self.cardinalities[v] for v in range(self.n_vars) if parents >> v & 1)
            self._configs[parents] = q
        ll = self.joint(parents | 1 << child) - self.joint(parents)
        value = ll - self.penalty * q * (self.cardinalities[child] - 1)
        self._local[key] = value
        return value

    def local_uncached(self, child: int, parents: int) -> float:
        """The same family score recomputed from the data by the textbook formula
        ``sum_jk N_jk log(N_jk / N_j)`` (for tests: no cache, no ``H`` identity)."""
        members = [v for v in range(self.n_vars) if parents >> v & 1]
        table: dict[tuple[int, ...], NDArray[np.int64]] = {}
        r = self.cardinalities[child]
        for row in range(self.n_rows):
            config = tuple(int(self._columns[v][row]) for v in members)
            counts = table.setdefault(config, np.zeros(r, dtype=np.int64))
            counts[self._columns[child][row]] += 1
        ll = 0.0
        for counts in table.values():
            total = counts.sum()
            ll += sum(float(n) * math.log(n / total) for n in counts if n > 0)
        q = math.prod(self.cardinalities[v] for v in members)
        return ll - self.penalty * q * (r - 1)

    def score(self, parents: Sequence[int]) -> float:
        """The network's BIC: the sum of its families' terms (``parents[i]``: ``i``'s mask)."""
        return math.fsum(self.local(i, mask) for i, mask in enumerate(parents))


def _descendants(children: Sequence[int]) -> list[int]:
    """Bit mask of every node reachable from each node (the node itself excluded), for a DAG:
    each node's mask is its children's masks and bits, each node and edge visited once."""
    out = [-1] * len(children)

    def visit(v: int) -> int:
        if out[v] < 0:
            mask = 0
            rest = children[v]
            while rest:
                low = rest & -rest
                mask |= low | visit(low.bit_length() - 1)
                rest ^= low
            out[v] = mask
        return out[v]

    for v in range(len(children)):
        visit(v)
    return out


def _hill_climb(scorer: BicScorer, parents: list[int], max_indegree: int, epsilon: float) -> tuple[list[int], int]:
    """Greedy single-edge search from ``parents`` (see the module doc); returns the parent
    masks and the number of moves made."""
    n = scorer.n_vars
    parents = list(parents)
    local = [scorer.local(i, parents[i]) for i in range(n)]
    # delta[i, j]: change of i's term when j joins or leaves i's parents.
    delta = np.full((n, n), -np.inf)
    edge = np.zeros((n, n), dtype=bool)  # edge[i, j]: j -> i
    for i in range(n):
        for j in range(n):
            edge[i, j] = bool(parents[i] >> j & 1)

    def refresh(i: int) -> None:
        scorer.prefetch(i, parents[i])
        local[i] = scorer.local(i, parents[i])
        for j in range(n):
            if j != i:
                delta[i, j] = scorer.local(i, parents[i] ^ 1 << j) - local[i]

    for i in range(n):
        refresh(i)
    off_diagonal = ~np.eye(n, dtype=bool)
    moves = 0
    while True:
        adjacency = edge.T.astype(np.int64)  # adjacency[a, b]: a -> b
        reach = adjacency.copy()
        for _ in range(max(1, (n - 1).bit_length())):
            reach = ((reach + reach @ reach) > 0).astype(np.int64)
        reach_bool = reach > 0  # reach_bool[a, b]: a path a ~> b
        indegree = edge.sum(axis=1)
        room = indegree < max_indegree
        add_ok = off_diagonal & ~edge & ~reach_bool & room[:, None]
        # Reversing j -> i is acyclic iff no other path j ~> i: no child c != i of j reaches i.
        other_path = (reach.T @ edge.astype(np.int64)) > 0  # [i, j]: some c with j -> c, c ~> i
        rev_ok = edge & ~other_path & room[None, :]
        values = np.stack([
            np.where(add_ok, delta, -np.inf),
            np.where(edge, delta, -np.inf),
            np.where(rev_ok, delta + delta.T, -np.inf),
        ])
        flat = int(np.argmax(values))
        kind, row, column = (int(k) for k in np.unravel_index(flat, values.shape))
        if not values[kind, row, column] > epsilon:
            return parents, moves
        i, j = row, column
        if kind == 0:
            parents[i] |= 1 << j
            edge[i, j] = True
            refresh(i)
        elif kind == 1:
            parents[i] &= ~(1 << j)
            edge[i, j] = False
            refresh(i)
        else:
            parents[i] &= ~(1 << j)
            parents[j] |= 1 << i
            edge[i, j], edge[j, i] = False, True
            refresh(i)
            refresh(j)
        moves += 1


def _start_temperature(scorer: BicScorer, parents: list[int]) -> float:
    """The median cost (nats) of the single-edge additions and removals that lower the score
    of the graph ``parents``, over ln 2: a typical worsening move is accepted with probability
    1/2 at the start (White's rule). ``log(N) / 2`` if no move lowers it."""
    n = scorer.n_vars
    costs = []
    for i in range(n):
        own = scorer.local(i, parents[i])
        for j in range(n):
            if j != i and not parents[j] >> i & 1:
                change = scorer.local(i, parents[i] ^ 1 << j) - own
                if change < 0:
                    costs.append(-change)
    return float(np.median(costs)) / math.log(2.0) if costs else scorer.penalty


@dataclass(frozen=True)
class _AnnealStats:
    accepted: int
    rejected_illegal: int


def _anneal(scorer: BicScorer, parents: list[int], rng: np.random.Generator, n_steps: int, t0: float,
            t_end: float, max_indegree: int) -> tuple[list[int], list[int], _AnnealStats]:
    """Simulated annealing from ``parents`` (see the module doc); returns the best graph seen
    and the chain's last graph."""
    n = scorer.n_vars
    current = list(parents)
    children = [0] * n
    for i in range(n):
        for j in range(n):
            if current[i] >> j & 1:
                children[j] |= 1 << i
    indegree = [bin(m).count("1") for m in current]
    descendants = _descendants(children)
    local = [scorer.local(i, current[i]) for i in range(n)]
    total = math.fsum(local)
    best, best_total = list(current), total
    first = rng.integers(0, n, size=n_steps)
    second = rng.integers(0, n - 1, size=n_steps)
    second += second >= first
    coin = rng.random(n_steps).tolist()
    # Metropolis: accept a change d with probability exp(d / T), i.e. when d >= T log(u).
    temperatures = t0 * (t_end / t0) ** (np.arange(n_steps) / max(1, n_steps - 1))
    with np.errstate(divide="ignore"):
        thresholds = (temperatures * np.log(rng.random(n_steps))).tolist()
    firsts, seconds = first.tolist(), second.tolist()
    cached = scorer._local.get  # most proposals revisit a family: skip the method call on a hit
    accepted = illegal = 0
    grown = False
    for k in range(n_steps):
        u, v = firsts[k], seconds[k]
        if current[v] >> u & 1:  # u -> v exists
            tail, head = u, v
        elif current[u] >> v & 1:  # v -> u exists
            tail, head = v, u
        else:
            tail = head = -1
        if tail < 0:  # add u -> v: a cycle iff v already reaches u
            if indegree[v] >= max_indegree or descendants[v] >> u & 1:
                illegal += 1
                continue
            new_v = current[v] | 1 << u
            change = (cached((v, new_v)) or scorer.local(v, new_v)) - local[v]
            if change < thresholds[k]:
                continue
            current[v] = new_v
            children[u] |= 1 << v
            indegree[v] += 1
            local[v] += change
            # An added edge only grows reachability: u and whatever reaches u now reach v's set.
            gained = 1 << v | descendants[v]
            for w in range(n):
                if w == u or descendants[w] >> u & 1:
                    descendants[w] |= gained
            grown = True
        elif coin[k] < 0.5:  # remove tail -> head
            new_head = current[head] & ~(1 << tail)
            change = (cached((head, new_head)) or scorer.local(head, new_head)) - local[head]
            if change < thresholds[k]:
                continue
            current[head] = new_head
            children[tail] &= ~(1 << head)
            indegree[head] -= 1
            local[head] += change
        else:  # reverse tail -> head: a cycle iff another child of tail reaches head
            others = children[tail] & ~(1 << head)
            cyclic = False
            while others and not cyclic:
                low = others & -others
                cyclic = bool(descendants[low.bit_length() - 1] >> head & 1)
                others ^= low
            if cyclic or indegree[tail] >= max_indegree:
                illegal += 1
                continue
            new_head = current[head] & ~(1 << tail)
            new_tail = current[tail] | 1 << head
            d_head = (cached((head, new_head)) or scorer.local(head, new_head)) - local[head]
            d_tail = (cached((tail, new_tail)) or scorer.local(tail, new_tail)) - local[tail]
            change = d_head + d_tail
            if change < thresholds[k]:
                continue
            current[head], current[tail] = new_head, new_tail
            children[tail] &= ~(1 << head)
            children[head] |= 1 << tail
            indegree[head] -= 1
            indegree[tail] += 1
            local[head] += d_head
            local[tail] += d_tail
        accepted += 1
        total += change
        if not grown:  # a removal can shrink reachability anywhere upstream: recount
            descendants = _descendants(children)
        grown = False
        if total > best_total:
            # Compare exact sums: the running total drifts by rounding over many steps.
            total = math.fsum(scorer.local(i, current[i]) for i in range(n))
            if total > best_total:
                best, best_total = list(current), total
    return best, current, _AnnealStats(accepted, illegal)


@dataclass(frozen=True)
class StructureResult:
    """What :func:`search_structure` found.

    Attributes
    ----------
    model : pgmpy.models.DiscreteBayesianNetwork
        The network (fitted by BDeu, ESS 1, when ``fit=True``).
    edges : list of (parent, child)
        Its edges, ordered by (child, parent) column index.
    hc_bic : float
        BIC (eq. 5) of the hill-climbed network.
    sa_bic : float or None
        BIC of the annealed network (``search="hc+sa"``), at least ``hc_bic``.
    bic : float
        BIC of the returned network.
    stats : dict
        Moves, annealing acceptances, families scored, data passes and seconds per stage.
    """

    model: DiscreteBayesianNetwork
    edges: list[tuple[Any, Any]]
    hc_bic: float
    sa_bic: float | None
    bic: float
    stats: dict[str, Any] = field(default_factory=dict)


def _check_search(search: Any, seed: Any, max_indegree: Any, sa_steps: Any, t0: Any, t_end: Any, epsilon: Any,
                  n_vars: int, n_rows: int) -> tuple[str, int, int, int, float | None, float | None, float]:
    """Validates the search options (before any work); returns them normalised."""
    if search not in SEARCHES:
        raise InvalidParameterError(f"invalid search = {search!r}: must be one of {', '.join(map(repr, SEARCHES))}")
    seed = _validate.integer("seed", seed)
    indegree = n_vars if max_indegree is None else _validate.integer("max_indegree", max_indegree)
    steps = 200 * n_vars if sa_steps is None else _validate.integer("sa_steps", sa_steps, minimum=1)
    start = None if t0 is None else _validate.real("t0", t0)
    if start is not None and not (math.isfinite(start) and start > 0):
        raise InvalidParameterError(f"invalid t0 = {start!r}: must be finite and > 0")
    end = None if t_end is None else _validate.real("t_end", t_end)
    if end is not None and not (math.isfinite(end) and 0 < end and (start is None or end <= start)):
        raise InvalidParameterError(f"invalid t_end = {end!r}: must be finite, > 0 and <= t0 = {start!r}")
    eps = _validate.real("epsilon", epsilon)
    if not (math.isfinite(eps) and eps >= 0):
        raise InvalidParameterError(f"invalid epsilon = {eps!r}: must be finite and >= 0")
    return search, seed, indegree, steps, start, end, eps


def search_structure(
    data: pd.DataFrame,
    search: str = "hc+sa",
    seed: int = 0,
    *,
    max_indegree: int | None = None,
    sa_steps: int | None = None,
    t0: float | None = None,
    t_end: float | None = None,
    epsilon: float = 1e-4,
    fit: bool = True,
) -> StructureResult:
    """Learns a network's structure from ``data`` and reports the search (see the module doc).

    Parameters are :func:`learn_structure`'s.

    Returns
    -------
    StructureResult
        The network, its edges, the hill-climbed and annealed BIC and the search's counts.
    """
    start = time.perf_counter()
    encoded = _encode(data)
    n_rows, n_vars = encoded.codes.shape
    search, seed, indegree, steps, temp0, temp1, eps = _check_search(
        search, seed, max_indegree, sa_steps, t0, t_end, epsilon, n_vars, n_rows)
    fit = _validate.boolean("fit", fit)
    scorer = BicScorer(encoded.codes, [len(s) for s in encoded.states])
    parents, hc_moves = _hill_climb(scorer, [0] * n_vars, indegree, eps)
    hc_bic = scorer.score(parents)
    stats: dict[str, Any] = {"hc_moves": hc_moves}
    sa_bic = None
    if search == "hc+sa" and n_vars > 1:
        hot = _start_temperature(scorer, parents) if temp0 is None else temp0
        cold = hot / 1000.0 if temp1 is None else min(temp1, hot)
        best_seen, last, anneal_stats = _anneal(scorer, parents, np.random.default_rng(seed), steps, hot, cold, indegree)
        # Polish both the best graph seen and the cooled chain's last one; keep the better
        # (the first on a tie).
        annealed, polish_moves = _hill_climb(scorer, best_seen, indegree, eps)
        sa_bic = scorer.score(annealed)
        end, end_moves = _hill_climb(scorer, last, indegree, eps)
        if scorer.score(end) > sa_bic:
            annealed, polish_moves, sa_bic = end, end_moves, scorer.score(end)
        if sa_bic >= hc_bic:
            parents = annealed
        else:  # cannot happen (the annealer starts at the hill-climbed graph); kept as a guard
            sa_bic = hc_bic
        stats.update(sa_steps=steps, sa_t0=hot, sa_t_end=cold, sa_accepted=anneal_stats.accepted,
                     sa_rejected_illegal=anneal_stats.rejected_illegal, polish_moves=polish_moves)
    elif search == "hc+sa":
        sa_bic = hc_bic
    stats.update(families_scored=len(scorer._local), sets_counted=scorer.n_counted,
                 search_s=time.perf_counter() - start)
    edges = [(encoded.names[j], encoded.names[i]) for i in range(n_vars) for j in range(n_vars) if parents[i] >> j & 1]
    model = _network(encoded, edges, data if fit else None)
    stats["total_s"] = time.perf_counter() - start
    return StructureResult(model, edges, hc_bic, sa_bic, sa_bic if sa_bic is not None else hc_bic, stats)


def _network(encoded: _Encoded, edges: list[tuple[Any, Any]], data: pd.DataFrame | None) -> DiscreteBayesianNetwork:
    """The pgmpy network of ``edges`` over every variable, fitted by BDeu (ESS 1) if ``data``."""
    from pgmpy.models import DiscreteBayesianNetwork

    model = DiscreteBayesianNetwork()
    model.add_nodes_from(encoded.names)
    model.add_edges_from(edges)
    if data is not None:
        from pgmpy.parameter_estimator import DiscreteBayesianEstimator

        states = dict(zip(encoded.names, encoded.states))
        model.fit(data, estimator=DiscreteBayesianEstimator(
            state_names=states, prior_type="BDeu", equivalent_sample_size=1))
    return model


def learn_structure(
    data: pd.DataFrame,
    search: str = "hc+sa",
    seed: int = 0,
    *,
    max_indegree: int | None = None,
    sa_steps: int | None = None,
    t0: float | None = None,
    t_end: float | None = None,
    epsilon: float = 1e-4,
    fit: bool = True,
) -> DiscreteBayesianNetwork:
    """Learns a Bayesian network from discrete data by BIC (eq. 5): hill climbing, then
    (``search="hc+sa"``) simulated annealing from its result (section IV-D; the moves, the
    temperature schedule and the stop rule are in the module doc).

    Parameters
    ----------
    data : pandas.DataFrame
        One row per observation, one discrete column per variable (integers, booleans,
        strings or categories; no missing values). A variable's states are its sorted
        observed values.
    search : {"hc", "hc+sa"}
        Hill climbing alone, or followed by simulated annealing.
    seed : int
        Seeds the annealer (numpy PCG64); hill climbing is deterministic.
    max_indegree : int, optional
        At most this many parents per variable (no limit by default).
    sa_steps : int, optional
        Annealing proposals (default 200 x the number of variables).
    t0, t_end : float, optional
        Start and end temperatures in nats (defaults: White's rule from the hill-climbed graph,
        see the module doc, and ``t0 / 1000``).
    epsilon : float
        Hill climbing stops when no move gains more than this (pgmpy's default, 1e-4).
    fit : bool
        Fit the conditional probability tables (BDeu, equivalent sample size 1), or return
        the structure only.

    Returns
    -------
    pgmpy.models.DiscreteBayesianNetwork
        Every column a node; fitted unless ``fit=False``.

    Raises
    ------
    afford.InvalidTypeError
        ``data`` is not a DataFrame, or an option has the wrong type.
    afford.InvalidParameterError
        Empty data, a non-discrete column, missing values, an unknown ``search`` or an option
        out of range; the message names the parameter.

    Examples
    --------
    >>> import pandas as pd
    >>> from afford.learn.bn import learn_structure
    >>> data = pd.DataFrame({"a": [0, 1] * 50, "b": [0, 1] * 50, "c": [0, 0, 1, 1] * 25})
    >>> sorted(learn_structure(data, search="hc", fit=False).edges())  # a tie: the lower child index wins
    [('b', 'a')]
    """
    return search_structure(data, search, seed, max_indegree=max_indegree, sa_steps=sa_steps, t0=t0, t_end=t_end,
                            epsilon=epsilon, fit=fit).model


def bic_score(data: pd.DataFrame, model: Any) -> float:
    """The BIC (eq. 5, ``s(N) = log(N) / 2``, natural log) of ``model``'s structure on ``data``.

    Parameters
    ----------
    data : pandas.DataFrame
        Discrete columns, as for :func:`learn_structure`; must hold every node of ``model``.
    model : pgmpy DAG or DiscreteBayesianNetwork
        Only its graph is used (its parameters, if any, are not).

    Returns
    -------
    float
        ``sum_i [ll(i | Pa_i) - log(N) / 2 * q_i (r_i - 1)]``, equal to pgmpy's ``BIC`` score.

    Raises
    ------
    afford.InvalidParameterError
        Bad ``data`` (see :func:`learn_structure`), or a node of ``model`` that is not a column.
    """
    if not (hasattr(model, "nodes") and hasattr(model, "predecessors")):
        raise _validate.type_error("model", model, "a pgmpy DAG or DiscreteBayesianNetwork")
    encoded = _encode(data)
    index = {name: i for i, name in enumerate(encoded.names)}
    missing = [node for node in model.nodes() if node not in index]
    if missing:
        raise InvalidParameterError(f"invalid model: nodes {missing!r} are not columns of data")
    scorer = BicScorer(encoded.codes, [len(s) for s in encoded.states])
    parents = [0] * len(encoded.names)
    for node in model.nodes():
        for parent in model.predecessors(node):
            parents[index[node]] |= 1 << index[parent]
    # Columns that are not nodes of the model are not scored.
    return math.fsum(scorer.local(index[node], parents[index[node]]) for node in model.nodes())


@dataclass(frozen=True)
class WeightedQuery:
    """What :func:`query_weighted` estimated.

    Attributes
    ----------
    posterior : dict
        variable -> {state: probability}, as :func:`query` returns it.
    effective_samples : float
        Kish's effective sample size of the weights, ``(sum w)^2 / sum w^2`` (``n_samples``
        when every weight is equal).
    n_samples : int
        Samples drawn.
    """

    posterior: dict[Any, dict[Any, float]]
    effective_samples: float
    n_samples: int


def query(
    model: DiscreteBayesianNetwork,
    variables: Sequence[Any],
    evidence: Mapping[Any, Any] | None = None,
    *,
    n_samples: int = 10_000,
    seed: int = 0,
) -> dict[Any, dict[Any, float]]:
    """``P(variable | evidence)`` for each query variable, by pgmpy's likelihood weighting
    (``BayesianModelSampling.likelihood_weighted_sample``, seeded).

    Parameters
    ----------
    model : pgmpy.models.DiscreteBayesianNetwork
        A fitted network.
    variables : sequence
        The query variables (nodes of ``model``, not in ``evidence``).
    evidence : mapping, optional
        Observed variable -> state.
    n_samples : int
        Weighted samples drawn.
    seed : int
        Seeds pgmpy's sampler.

    Returns
    -------
    dict
        variable -> {state: probability} over every state of the variable (summing to 1).

    Raises
    ------
    afford.InvalidParameterError
        Unknown variables or states, a query variable in the evidence, an unfitted model, or
        evidence of probability zero under the model (every sample weighs 0).
    """
    return query_weighted(model, variables, evidence, n_samples=n_samples, seed=seed).posterior


def query_weighted(
    model: DiscreteBayesianNetwork,
    variables: Sequence[Any],
    evidence: Mapping[Any, Any] | None = None,
    *,
    n_samples: int = 10_000,
    seed: int = 0,
) -> WeightedQuery:
    """:func:`query` with the sample weights' effective size (Kish's ``(sum w)^2 / sum w^2``):
    evidence downstream of sampled variables makes the weights uneven and the estimate noisier
    than ``n_samples`` suggests (its standard error is about ``sqrt(p (1 - p) / effective)``).

    Parameters are :func:`query`'s.

    Returns
    -------
    WeightedQuery

    Raises
    ------
    afford.InvalidParameterError
        Unknown variables or states, a query variable in the evidence, an unfitted model, or
        evidence of probability zero under the model (every sample weighs 0).
    """
    import warnings

    from pgmpy.factors.discrete import State

    with warnings.catch_warnings():
        # pgmpy 1.1's sampling module imports its own deprecated pgmpy.estimators.StructureScore.
        warnings.simplefilter("ignore", FutureWarning)
        from pgmpy.sampling import BayesianModelSampling

    evidence = dict(evidence or {})
    n_samples = _validate.integer("n_samples", n_samples, minimum=1)
    seed = _validate.integer("seed", seed, minimum=0, maximum=2**32 - 1)
    nodes = set(model.nodes())
    cpds = {cpd.variable: cpd for cpd in model.get_cpds()}
    if set(cpds) != nodes:
        raise InvalidParameterError("invalid model: not fitted (a node has no CPD)")
    variables = list(variables)
    for name in [*variables, *evidence]:
        if name not in nodes:
            raise InvalidParameterError(f"invalid variable {name!r}: not a node of the model")
    overlap = [v for v in variables if v in evidence]
    if overlap or not variables:
        raise InvalidParameterError(f"invalid variables = {variables!r}: need at least one, none in the evidence")
    for name, state in evidence.items():
        if state not in cpds[name].state_names[name]:
            raise InvalidParameterError(f"invalid evidence {name!r} = {state!r}: states are {cpds[name].state_names[name]!r}")
    sampler = BayesianModelSampling(model)
    with warnings.catch_warnings():
        # pgmpy 1.1.2 calls DataFrame.drop(inplace=True), which pandas >= 3.1 deprecates.
        warnings.filterwarnings("ignore", message="The inplace keyword")
        samples = sampler.likelihood_weighted_sample(
            evidence=[State(k, v) for k, v in evidence.items()], size=n_samples, seed=seed, show_progress=False, n_jobs=1)
    weights = samples["_weight"].to_numpy(dtype=np.float64)
    total = math.fsum(weights)
    if not total > 0:
        raise InvalidParameterError(f"invalid evidence = {evidence!r}: probability zero under the model")
    out: dict[Any, dict[Any, float]] = {}
    for name in variables:
        column = samples[name].to_numpy()
        out[name] = {state: math.fsum(weights[column == state]) / total for state in cpds[name].state_names[name]}
    return WeightedQuery(out, total * total / math.fsum(weights * weights), n_samples)


def _config_index(codes: NDArray[np.int64], members: Sequence[int], cards: Sequence[int]) -> NDArray[np.int64]:
    """Each row's parent-configuration index over ``members`` (mixed radix, first member slowest)."""
    index = np.zeros(codes.shape[0], dtype=np.int64)
    for v in members:
        index = index * cards[v] + codes[:, v]
    return index


def _bdeu_log_tables(codes: NDArray[np.int64], cards: Sequence[int], parents: Sequence[Sequence[int]],
                     ess: float) -> list[NDArray[np.float64]]:
    """``log P(x_i | pa_i)`` tables ``(q_i, r_i)`` by BDeu (pgmpy's estimate): ``(N_ijk + ess /
    (q_i r_i)) / (N_ij + ess / q_i)`` from the rows ``codes``."""
    tables = []
    for i, members in enumerate(parents):
        q = math.prod(cards[v] for v in members)
        r = cards[i]
        counts = np.bincount(_config_index(codes, members, cards) * r + codes[:, i], minlength=q * r)
        smoothed = counts.reshape(q, r).astype(np.float64) + ess / (q * r)
        tables.append(np.log(smoothed) - np.log(smoothed.sum(axis=1, keepdims=True)))
    return tables


@dataclass(frozen=True)
class CrossValidation:
    """What :func:`cross_validate` measured.

    Attributes
    ----------
    loss_mean, loss_std : float
        Mean and (population) standard deviation over the folds of each fold's negative
        log-likelihood per held-out row (natural log).
    fold_losses : list of float
        Each fold's loss.
    prediction_error : dict
        variable -> fraction of held-out rows (all folds) whose value is not the most probable
        one given every other variable of the row.
    fold_edges : list of list of (parent, child)
        Each fold's learned structure.
    hc_bic, sa_bic : list
        Each fold's hill-climbed and annealed BIC on its training rows.
    """

    loss_mean: float
    loss_std: float
    fold_losses: list[float]
    prediction_error: dict[Any, float]
    fold_edges: list[list[tuple[Any, Any]]]
    hc_bic: list[float]
    sa_bic: list[float | None]


def fold_indices(n_rows: int, folds: int, seed: int) -> list[tuple[NDArray[np.int64], NDArray[np.int64]]]:
    """The ``(train, test)`` row indices of each fold of :func:`cross_validate`: the rows are
    shuffled by numpy's PCG64 from ``seed`` and split into ``folds`` nearly equal test sets
    (``numpy.array_split``); each fold trains on every other row (sorted). The test sets are
    disjoint and cover every row once.

    Raises
    ------
    afford.InvalidParameterError
        ``n_rows`` < 1, ``folds`` < 2 or above ``n_rows``, a negative ``seed``.
    """
    n_rows = _validate.integer("n_rows", n_rows, minimum=1)
    folds = _validate.integer("folds", folds, minimum=2)
    if folds > n_rows:
        raise InvalidParameterError(f"invalid folds = {folds}: data has only {n_rows} rows")
    seed = _validate.integer("seed", seed)
    order = np.random.default_rng(seed).permutation(n_rows)
    return [(np.setdiff1d(order, test), test) for test in np.array_split(order, folds)]


def _with_domain(encoded: _Encoded, states: Mapping[Any, Sequence[Any]]) -> _Encoded:
    """``encoded`` with each named variable's states widened to its observed ones plus
    ``states[name]`` (sorted, as pgmpy orders them), the codes renumbered to match."""
    names = list(encoded.names)
    unknown = [name for name in states if name not in names]
    if unknown:
        raise InvalidParameterError(f"invalid states: {unknown!r} are not columns of data")
    codes = encoded.codes.copy()
    out_states = []
    for i, name in enumerate(names):
        observed = encoded.states[i]
        if name not in states:
            out_states.append(observed)
            continue
        try:
            domain = sorted(set(observed) | set(states[name]))
        except TypeError:
            raise InvalidParameterError(f"invalid states[{name!r}] = {list(states[name])!r}: cannot be ordered with "
                                        f"the observed states {observed!r}") from None
        position = {state: k for k, state in enumerate(domain)}
        codes[:, i] = np.array([position[s] for s in observed], dtype=np.int64)[encoded.codes[:, i]]
        out_states.append(domain)
    return _Encoded(names, codes, out_states)


def cross_validate(
    data: pd.DataFrame,
    *,
    folds: int = 10,
    search: str = "hc+sa",
    seed: int = 0,
    equivalent_sample_size: float = 1.0,
    states: Mapping[Any, Sequence[Any]] | None = None,
    **search_options: Any,
) -> CrossValidation:
    """K-fold cross-validation of structure + parameter learning (seed 001's Fig. 5 and
    Table I): each fold learns a network (:func:`search_structure`, then BDeu parameters) on
    the other folds' rows only and is scored on its own rows.

    The loss is the negative log-likelihood per held-out row. The prediction error of a
    variable is the fraction of held-out rows where the most probable value given all the
    other variables (the posterior that likelihood weighting estimates, here computed exactly
    from the variable's Markov blanket: ``P(v | pa_v) prod_c P(c | pa_c)`` over its children
    ``c``; ties go to the first state) is not the row's value.

    Parameters
    ----------
    data : pandas.DataFrame
        Discrete columns (see :func:`learn_structure`). Each variable's states are those seen
        anywhere in ``data`` (the variable's domain; a state seen only in a test fold gets the
        prior's probability, not an error).
    folds : int
        Number of folds, at least 2 and at most the number of rows; rows are shuffled by
        ``seed`` and split into nearly equal folds.
    search, seed, **search_options
        Passed to :func:`search_structure` (``fit`` excluded); ``seed`` also shuffles the rows.
    equivalent_sample_size : float
        BDeu's equivalent sample size (> 0).
    states : mapping, optional
        variable -> states of its domain beyond those seen in ``data`` (e.g. a prefix of a
        longer run, where a state not seen yet still has its prior's share): the parameters and
        the loss use the widened domain; each fold's structure search sees only its rows.

    Returns
    -------
    CrossValidation

    Raises
    ------
    afford.InvalidParameterError
        Bad ``data``, ``folds`` out of range, a non-positive ``equivalent_sample_size``, a bad
        search option, or ``states`` naming a variable that is not a column.
    afford.InvalidTypeError
        ``states`` is not a mapping.
    """
    encoded = _encode(data)
    n_rows, n_vars = encoded.codes.shape
    splits = fold_indices(n_rows, folds, seed)
    if states is not None:
        if not isinstance(states, Mapping):
            raise _validate.type_error("states", states, "a mapping of variable -> states")
        encoded = _with_domain(encoded, states)
    ess = _validate.real("equivalent_sample_size", equivalent_sample_size)
    if not (math.isfinite(ess) and ess > 0):
        raise InvalidParameterError(f"invalid equivalent_sample_size = {ess!r}: must be finite and > 0")
    if "fit" in search_options:
        raise InvalidParameterError("invalid fit: cross_validate fits the parameters itself")
    cards = [len(domain) for domain in encoded.states]
    index = {name: i for i, name in enumerate(encoded.names)}
    losses: list[float] = []
    wrong = np.zeros(n_vars, dtype=np.int64)
    fold_edges, hc_bics, sa_bics = [], [], []
    for train, test in splits:
        result = search_structure(data.iloc[train], search, seed, fit=False, **search_options)
        parents: list[list[int]] = [[] for _ in range(n_vars)]
        for parent, child in result.edges:
            parents[index[child]].append(index[parent])
        for members in parents:
            members.sort()
        tables = _bdeu_log_tables(encoded.codes[train], cards, parents, ess)
        rows = encoded.codes[test]
        logp = sum(tables[i][_config_index(rows, parents[i], cards), rows[:, i]] for i in range(n_vars))
        losses.append(-float(np.mean(logp)))
        for v in range(n_vars):
            wrong[v] += int(np.count_nonzero(_markov_blanket_argmax(rows, v, parents, tables, cards) != rows[:, v]))
        fold_edges.append(result.edges)
        hc_bics.append(result.hc_bic)
        sa_bics.append(result.sa_bic)
    return CrossValidation(
        loss_mean=float(np.mean(losses)), loss_std=float(np.std(losses)), fold_losses=losses,
        prediction_error={name: float(wrong[i]) / n_rows for i, name in enumerate(encoded.names)},
        fold_edges=fold_edges, hc_bic=hc_bics, sa_bic=sa_bics)


def _markov_blanket_argmax(rows: NDArray[np.int64], v: int, parents: Sequence[Sequence[int]],
                           tables: Sequence[NDArray[np.float64]], cards: Sequence[int]) -> NDArray[np.int64]:
    """Each row's most probable state of ``v`` given all its other values (first on ties)."""
    children = [c for c in range(len(parents)) if v in parents[c]]
    scores = np.empty((rows.shape[0], cards[v]))
    trial = rows.copy()
    for state in range(cards[v]):
        trial[:, v] = state
        score = tables[v][_config_index(trial, parents[v], cards), state]
        for c in children:
            score = score + tables[c][_config_index(trial, parents[c], cards), trial[:, c]]
        scores[:, state] = score
    return np.argmax(scores, axis=1)


def _json_state(value: Any, variable: Any) -> Any:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, str):
        return value
    raise InvalidParameterError(f"invalid state {value!r} of variable {variable!r}: only str, int and bool states can be saved")


def save_network(model: DiscreteBayesianNetwork, path: str | os.PathLike[str]) -> Path:
    """Writes a fitted network into the directory ``path`` (created if needed), pickle-free:
    ``network.xml`` (pgmpy's XMLBIF writer) and ``model.json`` (format and each variable's
    original states, which XMLBIF stores as text); read it back with :func:`afford.learn.load`.

    Returns
    -------
    pathlib.Path
        The directory.

    Raises
    ------
    afford.InvalidParameterError
        An unfitted model, variable names that are not strings, or states that are not str,
        int or bool.
    afford.StorageError
        The directory or a file cannot be written.
    """
    from pgmpy.readwrite import XMLBIFWriter

    from afford import _fs

    cpds = {cpd.variable: cpd for cpd in model.get_cpds()}
    if set(cpds) != set(model.nodes()) or not model.nodes():
        raise InvalidParameterError("invalid model: not fitted (a node has no CPD)")
    states: dict[str, list[Any]] = {}
    for name in model.nodes():
        if not isinstance(name, str):
            raise InvalidParameterError(f"invalid variable name {name!r}: XMLBIF needs str names")
        states[name] = [_json_state(s, name) for s in cpds[name].state_names[name]]
    root = _fs.ensure_directory(path, parameter="path")
    _fs.atomic_write_text(root / _NETWORK_FILE, str(XMLBIFWriter(model)))
    document = {"format": MODEL_FORMAT, "format_version": MODEL_FORMAT_VERSION, "network": _NETWORK_FILE,
                "states": states}
    _fs.atomic_write_text(root / "model.json", json.dumps(document, indent=1) + "\n")
    return root


def _load(root: Path, document: dict[str, Any]) -> DiscreteBayesianNetwork:
    """Rebuilds a saved network (called by :func:`afford.learn.load` for ``MODEL_FORMAT``)."""
    from pgmpy.factors.discrete import TabularCPD
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.readwrite import XMLBIFReader

    if document.get("format_version") != MODEL_FORMAT_VERSION:
        raise InvalidParameterError(f"{root / 'model.json'} is not a {MODEL_FORMAT} v{MODEL_FORMAT_VERSION} file")
    if document.get("network") != _NETWORK_FILE:
        raise InvalidParameterError(f"network = {document.get('network')!r} in {root / 'model.json'}: expected {_NETWORK_FILE!r}")
    try:
        read = XMLBIFReader(path=str(root / _NETWORK_FILE)).get_model(state_name_type=str)
    except (OSError, ValueError, KeyError) as error:
        raise InvalidParameterError(f"{root / _NETWORK_FILE} is not an XMLBIF network: {error}") from None
    saved: dict[str, list[Any]] = document["states"]
    if set(saved) != set(read.nodes()):
        raise InvalidParameterError(f"{root}: model.json's variables do not match {_NETWORK_FILE}")
    model = DiscreteBayesianNetwork()
    model.add_nodes_from(sorted(read.nodes(), key=list(saved).index))
    model.add_edges_from(read.edges())
    for cpd in read.get_cpds():
        variables = cpd.variables
        if any(len(cpd.state_names[v]) != len(saved[v]) for v in variables):
            raise InvalidParameterError(f"{root}: states of {cpd.variable!r} do not match model.json")
        model.add_cpds(TabularCPD(
            cpd.variable, int(cpd.cardinality[0]), cpd.get_values(), evidence=variables[1:] or None,
            evidence_card=[int(c) for c in cpd.cardinality[1:]] or None,
            state_names={v: list(saved[v]) for v in variables}))
    model.check_model()
    return model


def __dir__() -> list[str]:
    return sorted(__all__)

