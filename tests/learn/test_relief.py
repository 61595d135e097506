"""afford.learn.ReliefF: sklearn estimator checks, skrebate equality, bad input."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.learn import ReliefF

sys.path.insert(0, str(Path(__file__).parent))
from relieff_reference import relieff_reference  # noqa: E402


def _expected_failed_checks(estimator: ReliefF) -> dict[str, str]:
    return {
        "check_fit2d_1feature": (
            "the check's labels are y = X[:, 0] cast to int, so a class may hold fewer samples than "
            "n_neighbors + 1; ReliefF then raises a ValueError that names n_neighbors and the class, "
            "not the feature count the check looks for"
        ),
    }


@parametrize_with_checks([ReliefF(n_neighbors=3)], expected_failed_checks=_expected_failed_checks)
def test_sklearn_estimator_checks(estimator: ReliefF, check) -> None:  # type: ignore[no-untyped-def]
    check(estimator)


def _mixed_data(seed: int, n: int = 60, m: int = 14) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, m)).astype(np.float32)
    x[:, 3] = rng.integers(0, 3, n)
    x[:, 7] = rng.integers(0, 2, n)
    x[:, 9] = np.round(rng.uniform(0, 1, n), 1)  # 11 values: continuous at threshold 10
    y = (x[:, 0] + 0.5 * x[:, 3] + rng.normal(scale=0.5, size=n) > 0.5).astype(int)
    return x, y


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("continuous_only", [True, False])
def test_equals_the_numpy_reference(seed: int, continuous_only: bool) -> None:
    x, y = _mixed_data(seed)
    if continuous_only:
        x = x[:, [0, 1, 2, 4, 5, 6]]
    weights = ReliefF(n_neighbors=5).fit(x, y).feature_importances_
    np.testing.assert_allclose(weights, relieff_reference(x, y, 5), atol=1e-6)


@pytest.mark.parametrize("continuous_only", [True, False])
def test_equals_skrebate(continuous_only: bool) -> None:
    # skrebate is pinned in the test extra: its absence is a broken set-up, never a skip.
    import skrebate

    x, y = _mixed_data(3)
    if continuous_only:
        x = x[:, [0, 1, 2, 4, 5, 6]]
    theirs = skrebate.ReliefF(n_neighbors=7, n_features_to_select=2, categorical_threshold=10).fit(x.astype(np.float64), y)
    ours = ReliefF(n_neighbors=7, discrete_threshold=10).fit(x, y)
    np.testing.assert_allclose(ours.feature_importances_, theirs.feature_importances_, atol=1e-6)


def test_finds_the_relevant_feature_and_selects() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(100, 8))
    y = (x[:, 5] > 0).astype(int)
    r = ReliefF(n_neighbors=5, n_features_to_select=2).fit(x, y)
    assert int(np.argmax(r.feature_importances_)) == 5
    assert r.n_features_in_ == 8
    assert r.transform(x).shape == (100, 2) and 5 in r.get_support(indices=True)
    threshold = float(np.sort(r.feature_importances_)[-2] + 1e-12)
    assert r.get_support(indices=True, threshold=threshold).tolist() == [5]
    assert ReliefF(n_neighbors=5, threshold=threshold).fit_transform(x, y).shape == (100, 1)


def test_no_work_in_init() -> None:
    r = ReliefF(n_neighbors=-3, discrete_threshold="x")  # type: ignore[arg-type]
    assert r.get_params()["n_neighbors"] == -3
    with pytest.raises(ValueError, match="n_neighbors"):
        r.fit(np.zeros((5, 2)), [0, 1, 0, 1, 0])


@pytest.mark.parametrize(
    ("x", "y", "message"),
    [
        (np.array([[0.0, 1.0], [np.nan, 2.0], [1.0, 0.0], [2.0, 2.0]]), [0, 1, 0, 1], "NaN"),
        (np.arange(8.0).reshape(4, 2), [1, 1, 1, 1], "one class"),
        (np.arange(8.0).reshape(4, 2), [0, 1, 0, 1], "n_neighbors"),
    ],
)
def test_bad_input_raises_value_error(x: np.ndarray, y: list[int], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ReliefF(n_neighbors=4 if message == "n_neighbors" else 1).fit(x, y)


_INTERRUPTIBLE_FIT = """
import sys
import numpy as np
from afford.learn import ReliefF
rng = np.random.default_rng(0)
small_x = rng.random((60, 30), dtype=np.float32)
small_y = rng.integers(0, 2, 60)
estimator = ReliefF(n_neighbors=3, threads=1)
before = estimator.fit(small_x, small_y).feature_importances_.copy()
x = rng.random((4000, 6000), dtype=np.float32)
y = rng.integers(0, 2, 4000)
print("start", flush=True)
try:
    estimator.fit(x, y)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    # Nothing of the interrupted call lingers: the same estimator refits to the same bits.
    after = estimator.fit(small_x, small_y).feature_importances_
    print("refit", "same" if after.tobytes() == before.tobytes() else "different", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_ctrl_c_during_fit_is_keyboard_interrupt_at_once() -> None:
    # 4000 x 6000 on one thread takes about 12 s (its distance matrix alone about 10 s): the
    # interrupt must come after the distance tiles in flight, not after the whole fit.
    process = subprocess.Popen([sys.executable, "-c", _INTERRUPTIBLE_FIT], stdout=subprocess.PIPE, text=True)
    assert process.stdout is not None and process.stdout.readline().strip() == "start"
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    start = time.monotonic()
    output, _ = process.communicate(timeout=120)
    assert time.monotonic() - start < 2.0
    assert process.returncode == 130 and "KeyboardInterrupt" in output, output
    assert "refit same" in output, output

