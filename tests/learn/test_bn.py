"""afford.learn.bn: eq. 5 against pgmpy's BIC and a textbook recount, the searches against
pgmpy's HillClimbSearch on data sampled from known networks, persistence and bad input."""

from __future__ import annotations

import itertools
import math
import warnings
from typing import Any

import networkx as nx
import numpy as np
import pandas as pd
import pytest

import afford.learn
from afford.exceptions import InvalidParameterError, InvalidTypeError
from afford.learn import bn

with warnings.catch_warnings():
    # pgmpy 1.1's sampling and search modules import its own deprecated pgmpy.estimators.
    warnings.simplefilter("ignore", FutureWarning)
    from pgmpy.base import DAG
    from pgmpy.causal_discovery import HillClimbSearch
    from pgmpy.inference import VariableElimination
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.sampling import BayesianModelSampling  # noqa: F401  (imported here under the filter)
    from pgmpy.structure_score import BIC

ASIA = [("asia", "tub"), ("smoke", "lung"), ("smoke", "bronc"), ("tub", "either"), ("lung", "either"),
        ("either", "xray"), ("either", "dysp"), ("bronc", "dysp")]


def _network(name: str) -> DiscreteBayesianNetwork:
    """A known network with seeded random CPDs: the asia structure, or a random DAG."""
    if name == "asia":
        model = DiscreteBayesianNetwork(ASIA)
        model.get_random_cpds(n_states=2, inplace=True, seed=3)
        return model
    nodes, seed = (int(part) for part in name.split("-")[1:])
    rng = np.random.default_rng(seed)
    states = {f"x{i:02d}": int(k) for i, k in enumerate(rng.integers(2, 4, size=nodes))}
    return DiscreteBayesianNetwork.get_random(n_nodes=nodes, edge_prob=min(0.5, 3.0 / nodes), node_names=list(states),
                                              n_states=states, seed=seed)


def _sample(model: DiscreteBayesianNetwork, rows: int, seed: int) -> pd.DataFrame:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        data = model.simulate(rows, seed=seed, show_progress=False)
    # pgmpy's column order follows string hashing (it changes per process); the values do not.
    return data[sorted(data.columns)]


def _shd_cpdag(a: Any, b: Any) -> int:
    """Structural Hamming distance between the equivalence classes (CPDAGs) of two DAGs: the
    node pairs whose edge mark differs (none, either direction, undirected). BIC is score
    equivalent, so only the class is identifiable from data."""
    def marks(dag: Any) -> dict[frozenset[Any], Any]:
        pdag = DAG(list(dag.edges()))
        pdag.add_nodes_from(dag.nodes())
        cpdag = pdag.to_pdag()
        out: dict[frozenset[Any], Any] = {frozenset(e): tuple(e) for e in cpdag.directed_edges}
        out.update({frozenset(e): "-" for e in cpdag.undirected_edges})
        return out

    ma, mb = marks(a), marks(b)
    return sum(ma.get(pair) != mb.get(pair) for pair in set(ma) | set(mb))


def _pgmpy_hc(data: pd.DataFrame) -> Any:
    return HillClimbSearch(scoring_method="bic-d", return_type="dag", show_progress=False).fit(data).causal_graph_


NETWORKS = ["asia", "random-6-1", "random-10-2", "random-14-4"]


@pytest.fixture(scope="module")
def samples() -> dict[str, tuple[DiscreteBayesianNetwork, pd.DataFrame]]:
    out = {}
    for k, name in enumerate(NETWORKS):
        truth = _network(name)
        out[name] = (truth, _sample(truth, 500, seed=10 + k))
    return out


# ---------------------------------------------------------------------------------------------
# the score


@pytest.mark.parametrize("name", NETWORKS)
def test_bic_equals_pgmpy_bic(samples: Any, name: str) -> None:
    truth, data = samples[name]
    empty = DAG()
    empty.add_nodes_from(data.columns)
    learned = bn.learn_structure(data, "hc", fit=False)
    for model in (truth, empty, learned):
        ours = bn.bic_score(data, model)
        theirs = float(BIC(data).score(model))
        assert ours == pytest.approx(theirs, abs=1e-9, rel=0)


def test_local_score_is_eq5_by_a_textbook_recount(samples: Any) -> None:
    _, data = samples["random-10-2"]
    encoded = bn._encode(data)
    cards = [len(s) for s in encoded.states]
    scorer = bn.BicScorer(encoded.codes, cards)
    rng = np.random.default_rng(0)
    n = len(cards)
    for _ in range(40):
        child = int(rng.integers(n))
        mask = int(rng.integers(1 << n)) & ~(1 << child) & int(rng.integers(1 << n))
        cached = scorer.local(child, mask)
        assert scorer.local(child, mask) == cached  # a cache hit returns the same value
        assert cached == pytest.approx(scorer.local_uncached(child, mask), abs=1e-9, rel=0)
        # pgmpy's local score of the same family, by name
        names = [encoded.names[v] for v in range(n) if mask >> v & 1]
        assert cached == pytest.approx(float(BIC(data).local_score(encoded.names[child], tuple(names))), abs=1e-9, rel=0)


def test_cached_search_score_equals_a_recomputation(samples: Any) -> None:
    _, data = samples["random-14-4"]
    result = bn.search_structure(data, "hc+sa", seed=1, fit=False)
    assert result.bic == pytest.approx(bn.bic_score(data, result.model), abs=1e-9, rel=0)
    assert result.bic == pytest.approx(float(BIC(data).score(result.model)), abs=1e-9, rel=0)
    assert result.hc_bic == pytest.approx(bn.bic_score(data, bn.learn_structure(data, "hc", fit=False)), abs=1e-9, rel=0)


def test_large_parent_sets_renumber_their_configurations() -> None:
    # 11 parents of 3 states: 3**12 joint configurations, above the dense bincount limit.
    rng = np.random.default_rng(5)
    data = pd.DataFrame({f"p{i}": rng.integers(0, 3, size=300) for i in range(12)})
    model = DAG([(f"p{i}", "p11") for i in range(11)])
    assert 3**12 > bn._MAX_DENSE_CONFIGS
    assert bn.bic_score(data, model) == pytest.approx(float(BIC(data).score(model)), abs=1e-9, rel=0)


# ---------------------------------------------------------------------------------------------
# the searches


@pytest.mark.parametrize("name", NETWORKS)
def test_hc_sa_recovers_known_networks_at_least_as_well_as_pgmpy(name: str) -> None:
    # 2,000 rows: where BIC's optimum is near the truth (at 500 rows a higher BIC can sit
    # farther from these random networks' weak edges, for any search).
    truth = _network(name)
    data = _sample(truth, 2000, seed=10 + NETWORKS.index(name))
    ours = bn.search_structure(data, "hc+sa", seed=0, fit=False)
    theirs = _pgmpy_hc(data)
    assert _shd_cpdag(truth, ours.model) <= _shd_cpdag(truth, theirs)
    # and it scores at least as well as pgmpy's hill climbing
    assert ours.bic >= float(BIC(data).score(theirs)) - 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_annealed_bic_is_at_least_the_hill_climbed_bic(seed: int) -> None:
    truth = _network(f"random-{8 + seed}-{seed}")
    data = _sample(truth, 120 + 60 * seed, seed=seed)
    result = bn.search_structure(data, "hc+sa", seed=seed, fit=False)
    assert result.sa_bic is not None and result.sa_bic >= result.hc_bic
    assert result.bic == result.sa_bic


def test_searches_return_acyclic_graphs_within_max_indegree(samples: Any) -> None:
    _, data = samples["random-14-4"]
    for search, limit, seed in itertools.product(bn.SEARCHES, (None, 1, 2), (0, 1)):
        model = bn.learn_structure(data, search, seed=seed, max_indegree=limit, sa_steps=600, fit=False)
        assert nx.is_directed_acyclic_graph(model)
        assert set(model.nodes()) == set(data.columns)
        if limit is not None:
            assert max(model.in_degree(v) for v in model.nodes()) <= limit


def test_hill_climbing_stops_at_a_local_maximum(samples: Any) -> None:
    # No single legal edge change improves the result by more than epsilon (brute force, pgmpy's score).
    _, data = samples["random-10-2"]
    model = bn.learn_structure(data, "hc", fit=False)
    score = BIC(data)
    base = float(score.score(model))
    for a, b in itertools.permutations(data.columns, 2):
        trial = DAG(list(model.edges()))
        trial.add_nodes_from(data.columns)
        if trial.has_edge(a, b):
            trial.remove_edge(a, b)
            candidates = [trial.copy()]
            trial.add_edge(b, a)
            candidates.append(trial)
        elif not trial.has_edge(b, a):
            trial.add_edge(a, b)
            candidates = [trial]
        else:
            continue
        for candidate in candidates:
            if nx.is_directed_acyclic_graph(candidate):
                assert float(score.score(candidate)) <= base + 1e-4


def test_same_seed_same_network(samples: Any) -> None:
    _, data = samples["random-14-4"]
    first = bn.search_structure(data, "hc+sa", seed=7, fit=False)
    again = bn.search_structure(data, "hc+sa", seed=7, fit=False)
    assert first.edges == again.edges and first.bic == again.bic and first.stats["sa_accepted"] == again.stats["sa_accepted"]
    # Another seed is another chain (the proposals differ), and still never below hill climbing.
    other = bn.search_structure(data, "hc+sa", seed=8, fit=False)
    assert other.stats["sa_accepted"] != first.stats["sa_accepted"]
    assert other.sa_bic is not None and other.sa_bic >= other.hc_bic


def test_discrete_column_kinds_give_the_same_network() -> None:
    rng = np.random.default_rng(2)
    a = rng.integers(0, 3, size=400)
    b = (a + (rng.random(400) < 0.1)) % 3
    c = rng.random(400) < 0.5
    ints = pd.DataFrame({"a": a, "b": b, "c": c})
    texts = pd.DataFrame({"a": [f"s{v}" for v in a], "b": pd.Categorical([f"s{v}" for v in b], categories=["s2", "s0", "s1", "unused"]),
                          "c": c})
    r1, r2 = bn.search_structure(ints, "hc", fit=False), bn.search_structure(texts, "hc", fit=False)
    assert r1.edges == r2.edges and r1.bic == pytest.approx(r2.bic, abs=1e-9)
    assert r1.bic == pytest.approx(float(BIC(texts).score(r2.model)), abs=1e-9)


# ---------------------------------------------------------------------------------------------
# fitting, inference, persistence


def test_fitted_network_is_bdeu_with_ess_1(samples: Any) -> None:
    _, data = samples["asia"]
    model = bn.learn_structure(data, seed=0)
    model.check_model()
    cpd = model.get_cpds("either") if "either" in model.nodes() else model.get_cpds()[0]
    variable = cpd.variable
    parents = list(model.get_parents(variable))
    counts = data.groupby(parents + [variable], observed=False).size() if parents else data[variable].value_counts()
    r = len(cpd.state_names[variable])
    q = math.prod(len(cpd.state_names[p]) for p in parents)
    alpha = 1.0 / (q * r)
    # P(x | pa) = (N(x, pa) + 1/(q r)) / (N(pa) + 1/q), the BDeu estimate with ESS 1.
    values = cpd.get_values()
    for k, state in enumerate(cpd.state_names[variable]):
        if parents:
            continue
        assert values[k, 0] == pytest.approx((counts.get(state, 0) + alpha) / (len(data) + 1.0 / q), rel=1e-12)
    assert values.sum(axis=0) == pytest.approx(np.ones(values.shape[1]))


def test_query_by_likelihood_weighting_matches_exact_inference(samples: Any) -> None:
    truth, _ = samples["asia"]
    exact = VariableElimination(truth).query(["dysp"], evidence={"smoke": 1, "xray": 0}, show_progress=False)
    ours = bn.query(truth, ["dysp"], {"smoke": 1, "xray": 0}, n_samples=20_000, seed=3)
    for k, state in enumerate(exact.state_names["dysp"]):
        # 20,000 weighted samples: a standard error below 0.005.
        assert ours["dysp"][state] == pytest.approx(float(exact.values[k]), abs=0.02)
    assert sum(ours["dysp"].values()) == pytest.approx(1.0)
    assert bn.query(truth, ["dysp"], {"smoke": 1}, n_samples=500, seed=3) == bn.query(truth, ["dysp"], {"smoke": 1}, n_samples=500, seed=3)


def test_query_rejects_bad_requests(samples: Any) -> None:
    truth, _ = samples["asia"]
    with pytest.raises(InvalidParameterError, match="nope"):
        bn.query(truth, ["nope"], {})
    with pytest.raises(InvalidParameterError, match="evidence"):
        bn.query(truth, ["dysp"], {"smoke": 7})
    with pytest.raises(InvalidParameterError, match="variables"):
        bn.query(truth, ["dysp"], {"dysp": 0})
    with pytest.raises(InvalidParameterError, match="not fitted"):
        bn.query(DiscreteBayesianNetwork(ASIA), ["dysp"], {})


def test_save_and_load_round_trip(tmp_path: Any, samples: Any) -> None:
    _, data = samples["random-6-1"]
    data = data.assign(label=np.where(data.iloc[:, 0].astype(int) > 0, "yes", "no"), flag=data.iloc[:, 1].astype(int) > 0)
    data = data.astype({c: int for c in data.columns[:-2]})
    model = bn.learn_structure(data, seed=0)
    out = bn.save_network(model, tmp_path / "net")
    assert (out / "network.xml").exists() and (out / "model.json").exists()
    loaded = afford.learn.load(out)
    assert isinstance(loaded, DiscreteBayesianNetwork)
    assert set(loaded.edges()) == set(model.edges()) and set(loaded.nodes()) == set(model.nodes())
    for cpd in model.get_cpds():
        other = loaded.get_cpds(cpd.variable)
        assert other.state_names == cpd.state_names
        assert [type(s) for s in other.state_names[cpd.variable]] == [type(s) for s in cpd.state_names[cpd.variable]]
        order = [other.variables.index(v) for v in cpd.variables]
        assert np.allclose(np.transpose(other.values, order), cpd.values, rtol=0, atol=1e-12)


def test_save_refuses_an_unfitted_model(tmp_path: Any) -> None:
    with pytest.raises(InvalidParameterError, match="not fitted"):
        bn.save_network(DiscreteBayesianNetwork(ASIA), tmp_path / "net")


# ---------------------------------------------------------------------------------------------
# bad input


def test_bad_input_names_the_parameter() -> None:
    good = pd.DataFrame({"a": [0, 1, 0, 1], "b": [1, 1, 0, 0]})
    with pytest.raises(InvalidParameterError, match="data.*'x'.*float64"):
        bn.learn_structure(good.assign(x=[0.5, 1.0, 1.5, 2.0]))
    with pytest.raises(InvalidParameterError, match="data.*'x'.*float"):
        bn.learn_structure(good.assign(x=pd.Series([0.5, "a", "b", "c"], dtype=object)))
    with pytest.raises(InvalidParameterError, match="data.*empty"):
        bn.learn_structure(pd.DataFrame())
    with pytest.raises(InvalidParameterError, match="data.*empty"):
        bn.learn_structure(good.iloc[:0])
    with pytest.raises(InvalidParameterError, match="data.*missing"):
        bn.learn_structure(good.assign(x=["u", None, "v", "u"]))
    with pytest.raises(InvalidParameterError, match="data.*missing"):
        bn.learn_structure(good.assign(x=pd.Categorical(["u", None, "v", "u"])))
    with pytest.raises(InvalidParameterError, match="search = 'tabu'"):
        bn.learn_structure(good, search="tabu")
    with pytest.raises(InvalidParameterError, match="max_indegree"):
        bn.learn_structure(good, max_indegree=-1)
    with pytest.raises(InvalidParameterError, match="t0"):
        bn.learn_structure(good, t0=0.0)
    with pytest.raises(InvalidTypeError, match="data"):
        bn.learn_structure(np.zeros((4, 2), dtype=int))  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="model"):
        bn.bic_score(good, DAG([("a", "z")]))


def test_module_lists_its_public_api() -> None:
    assert sorted(bn.__all__) == dir(bn)
    for name in ("learn_structure", "bic_score", "save_network"):
        assert name in afford.learn.__all__


def test_bench_bn_through_the_cli(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    import afford.bench
    from afford.cli import main

    path = tmp_path / "bn.json"
    assert main(["bench", "bn", "--repeats", "1", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    result = json.loads(path.read_text())
    assert result["bench"] == "bn" and result["variables"] == 14 and result["rows"] == 400
    assert [c["case"] for c in result["cases"]] == ["afford hc", "afford hc+sa"]
    assert result["cases"][1]["bic"] >= result["cases"][0]["bic"]
    targets = [t.describe() for t in afford.bench.TARGETS if t.bench == "bn"]
    assert [t["target"] for t in result["targets"]] == targets and all(t["met"] is None for t in result["targets"])
    assert "--peers compares with pgmpy" in out and "| afford hc |" in out


# ---------------------------------------------------------------------------------------------
# cross-validation (Fig. 5's loss, Table I's prediction error)


def _folds(n_rows: int, folds: int, seed: int) -> list[np.ndarray]:
    order = np.random.default_rng(seed).permutation(n_rows)
    return [(np.setdiff1d(order, test), test) for test in np.array_split(order, folds)]


def _pgmpy_fold_model(data: pd.DataFrame, edges: Any, train: np.ndarray) -> DiscreteBayesianNetwork:
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator

    model = DiscreteBayesianNetwork()
    model.add_nodes_from(data.columns)
    model.add_edges_from(edges)
    states = {c: sorted(data[c].unique().tolist()) for c in data.columns}
    model.fit(data.iloc[train], estimator=DiscreteBayesianEstimator(state_names=states, prior_type="BDeu",
                                                                    equivalent_sample_size=1))
    return model


def test_cross_validated_loss_is_pgmpys_bdeu_log_likelihood_of_held_out_rows(samples: Any) -> None:
    _, data = samples["asia"]
    data = data.iloc[:200]
    cv = bn.cross_validate(data, folds=3, search="hc+sa", seed=4)
    assert len(cv.fold_losses) == 3 and cv.loss_mean == pytest.approx(np.mean(cv.fold_losses))
    for (train, test), edges, loss in zip(_folds(len(data), 3, 4), cv.fold_edges, cv.fold_losses):
        # the fold's structure comes from its training rows only
        assert edges == bn.search_structure(data.iloc[train], "hc+sa", 4, fit=False).edges
        model = _pgmpy_fold_model(data, edges, train)
        total = 0.0
        for _, row in data.iloc[test].iterrows():
            for cpd in model.get_cpds():
                total += math.log(cpd.get_value(**{v: row[v] for v in cpd.variables}))
        assert loss == pytest.approx(-total / len(test), abs=1e-9)


def test_prediction_error_is_the_exact_posterior_argmax(samples: Any) -> None:
    _, data = samples["asia"]
    data = data.iloc[:40]
    cv = bn.cross_validate(data, folds=2, search="hc", seed=1)
    wrong = dict.fromkeys(data.columns, 0)
    for (train, test), edges in zip(_folds(len(data), 2, 1), cv.fold_edges):
        inference = VariableElimination(_pgmpy_fold_model(data, edges, train))
        for _, row in data.iloc[test].iterrows():
            for v in data.columns:
                posterior = inference.query([v], evidence={u: row[u] for u in data.columns if u != v}, show_progress=False)
                best = posterior.state_names[v][int(np.argmax(posterior.values))]
                wrong[v] += best != row[v]
    assert cv.prediction_error == pytest.approx({v: n / len(data) for v, n in wrong.items()}, abs=1e-12)


def test_cross_validate_rejects_bad_options(samples: Any) -> None:
    _, data = samples["asia"]
    with pytest.raises(InvalidParameterError, match="folds"):
        bn.cross_validate(data.iloc[:5], folds=6)
    with pytest.raises(InvalidParameterError, match="folds"):
        bn.cross_validate(data, folds=1)
    with pytest.raises(InvalidParameterError, match="equivalent_sample_size"):
        bn.cross_validate(data, equivalent_sample_size=0.0)
    with pytest.raises(InvalidParameterError, match="search"):
        bn.cross_validate(data, search="nope")


def test_bench_bn_peers_time_pgmpy_and_pyagrum_on_the_same_data() -> None:
    import afford.bench

    result = afford.bench.bench_bn(variables=6, rows=150, repeats=1, peers=True, peer_repeats=1)
    peers = result["peers"]
    data = afford.bench.bn_bench_data(6, 150)
    pgmpy_case = next(c for c in peers["cases"] if c["case"].startswith("pgmpy"))
    # the reported BIC is the structure's score on the bench data (pgmpy's own BIC agrees)
    graph = _pgmpy_hc(data)
    assert pgmpy_case["bic"] == pytest.approx(float(BIC(data).score(graph)), abs=1e-9)
    measured = {t["metric"]: t["measured"] for t in result["targets"]}
    assert measured["speedup_pgmpy_hc"] == pytest.approx(pgmpy_case["median_ms"] / result["cases"][0]["median_ms"])
    if any(c["case"].startswith("pyAgrum") for c in peers["cases"]):
        assert measured["speedup_pyagrum_hc"] > 0
    else:  # not installed: the note says how to get it
        assert any(afford.bench.PEERS_HINT in n for n in peers["notes"])


def test_same_network_whatever_the_string_hash_seed() -> None:
    # Nothing in the search may depend on set or dict order of names (pgmpy's column order
    # does): a process with another PYTHONHASHSEED finds the same network and bits.
    import os
    import subprocess
    import sys

    script = (
        "import numpy as np, pandas as pd\n"
        "from afford.learn import bn\n"
        "rng = np.random.default_rng(0)\n"
        "a = rng.integers(0, 3, 300); b = (a + (rng.random(300) < 0.2)) % 3; c = (b * rng.integers(1, 3, 300)) % 4\n"
        "data = pd.DataFrame({'s_' + str(k): v for k, v in enumerate([a, b, c, rng.integers(0, 2, 300), (a + c) % 2])})\n"
        "data = data.astype({'s_0': str, 's_3': 'category'})\n"
        "e = bn._encode(data); scorer = bn.BicScorer(e.codes, [len(s) for s in e.states])\n"
        "hc, _ = bn._hill_climb(scorer, [0] * 5, 5, 1e-4)\n"
        "best, last, _ = bn._anneal(scorer, hc, np.random.default_rng(3), 400, 5.0, 0.005, 5)\n"
        "print(e.states, hc, best, last, repr(scorer.score(best)))\n"
    )
    import contextlib
    import io

    here = io.StringIO()
    with contextlib.redirect_stdout(here):
        exec(script, {})  # this process: whatever hash seed it started with
    hash_seed = "1" if os.environ.get("PYTHONHASHSEED") != "1" else "2"
    env = {**os.environ, "PYTHONHASHSEED": hash_seed}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout == here.getvalue()


def test_one_column_and_constant_columns() -> None:
    one = pd.DataFrame({"a": [0, 1, 1]})
    result = bn.search_structure(one, "hc+sa")
    assert result.edges == [] and result.sa_bic == result.hc_bic
    data = pd.DataFrame({"a": [0, 1, 1, 0, 1], "b": [1, 1, 1, 1, 1], "c": ["x", "y", "y", "x", "y"]})
    result = bn.search_structure(data, "hc+sa", fit=False)
    # a constant column has one state: no parameter, no likelihood, no edge worth its penalty
    assert all("b" not in edge for edge in result.edges)
    assert result.bic == pytest.approx(float(BIC(data).score(result.model)), abs=1e-9)
