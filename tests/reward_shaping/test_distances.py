"""DTW (against dtaidistance, and numba against numpy) and the Eq. (5)/(6) indices."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from dtaidistance import dtw as dtai
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import reward_shaping.distances
from reward_shaping.distances import (
    HAVE_NUMBA,
    DTWRows,
    dtw_channel_sum,
    dtw_distance,
    euclidean_index,
    time_warping_index,
)

FLOATS = st.floats(-100, 100, allow_nan=False, allow_infinity=False, width=64)
SERIES = arrays(np.float64, st.integers(1, 25), elements=FLOATS)
WINDOWS = st.one_of(st.none(), st.integers(0, 8))
BACKENDS = ["numba", "numpy"] if HAVE_NUMBA else ["numpy"]


def test_dtw_hand_example():
    # Warping [0, 1, 2] onto [0, 0, 1, 2, 2] costs nothing; vs [0, 2]: best path pays 1^2 once.
    assert dtw_distance([0.0, 1.0, 2.0], [0.0, 0.0, 1.0, 2.0, 2.0]) == 0.0
    assert dtw_distance([0.0, 1.0, 2.0], [0.0, 2.0]) == 1.0
    # Diagonal only (window=1): the Euclidean distance.
    assert dtw_distance([0.0, 3.0], [4.0, 3.0], window=1) == 4.0


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=150, deadline=None)
@given(x=SERIES, y=SERIES, window=WINDOWS)
def test_dtw_matches_dtaidistance(backend, x, y, window):
    ours = dtw_distance(x, y, window=window, backend=backend)
    # dtaidistance's Python version treats window=0 as an empty band; its docs and C version as
    # no band, which is what we follow.
    theirs = dtai.distance(x, y, window=None if window == 0 else window)
    # distance_fast with its default pruning returns inf for some unequal lengths (its upper
    # bound assumes equal lengths), so compare with pruning off.
    fast = dtai.distance_fast(x, y, window=window, use_pruning=False)
    assert ours == pytest.approx(theirs, rel=1e-12, abs=1e-12)
    assert ours == pytest.approx(fast, rel=1e-12, abs=1e-12)


@settings(max_examples=150, deadline=None)
@given(x=SERIES, y=SERIES, window=WINDOWS)
def test_numba_and_numpy_agree_exactly(x, y, window):
    if not HAVE_NUMBA:
        pytest.skip("numba not installed")
    assert dtw_distance(x, y, window, backend="numba") == dtw_distance(
        x, y, window, backend="numpy"
    )


@settings(max_examples=100, deadline=None)
@given(x=SERIES)
def test_dtw_self_distance_is_zero(x):
    assert dtw_distance(x, x) == 0.0


@settings(max_examples=150, deadline=None)
@given(
    st.integers(1, 30).flatmap(
        lambda n: st.tuples(
            arrays(np.float64, n, elements=FLOATS), arrays(np.float64, n, elements=FLOATS)
        )
    )
)
def test_dtw_at_most_euclidean_for_equal_lengths(pair):
    x, y = pair
    euclid = float(np.sqrt(np.sum((x - y) ** 2)))
    assert dtw_distance(x, y) <= euclid * (1 + 1e-12) + 1e-12
    assert dtw_distance(x, y, window=1) == pytest.approx(euclid, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_channel_sum_and_incremental_rows(backend):
    rng = np.random.default_rng(0)
    x = np.cumsum(rng.normal(size=(37, 3)), axis=0)
    y = np.cumsum(rng.normal(size=(23, 3)), axis=0)
    per_channel = sum(dtw_distance(x[:, i], y[:, i], backend=backend) for i in range(3))
    assert dtw_channel_sum(x, y, backend=backend) == pytest.approx(per_channel, rel=1e-14)
    assert dtw_channel_sum(x, y, window=4, backend=backend) == pytest.approx(
        sum(dtw_distance(x[:, i], y[:, i], window=4) for i in range(3)), rel=1e-14
    )
    rows = DTWRows(y, backend=backend)
    stop = 0
    for k in (1, 5, 0, 12, 19):
        total = rows.extend(x[stop : stop + k])
        stop += k
        assert total == dtw_channel_sum(x[:stop], y, backend=backend)  # exact, not approximate
    rows.reset()
    assert rows.extend(x[:3]) == dtw_channel_sum(x[:3], y, backend=backend)


def test_dtwrows_doctest_and_shape_check():
    assert doctest.testmod(reward_shaping.distances).failed == 0
    with pytest.raises(ValueError, match=r"shape \(k, 1\)"):
        DTWRows(np.zeros((3, 1))).extend(np.zeros((2, 2)))


def test_euclidean_index_hand_example():
    ref = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    assert euclidean_index(ref, ref, c=3.0) == 1.0
    cur = np.array([[0.0, 0.0], [1.0, 0.0]])  # channel 1 is off by 1 once
    assert euclidean_index(cur, ref, c=1.0) == 0.5
    assert euclidean_index(cur, ref, c=3.0) == 0.25
    # Channel distances add: channel 0 off by (3, 4) -> 5, channel 1 by 1 -> 1.
    cur = np.array([[3.0, 0.0], [5.0, 1.0], [2.0, 3.0]])
    assert euclidean_index(cur, ref, c=1.0) == pytest.approx(1 / 7)


def test_euclidean_index_pads_short_reference_with_last_sample():
    ref = np.array([[0.0], [1.0]])
    cur = np.array([[0.0], [1.0], [1.0], [3.0]])  # compared with [0, 1, 1, 1]
    assert euclidean_index(cur, ref, c=1.0) == pytest.approx(1 / 3)


def test_time_warping_index_hand_example():
    ref = np.array([[0.0], [1.0], [2.0]])
    assert time_warping_index(np.array([[0.0]]), ref, c=1.0) == pytest.approx(1 / (1 + 5**0.5))
    assert time_warping_index(np.array([[0.0], [1.0], [1.0], [2.0]]), ref, c=1.0) == 1.0


@settings(max_examples=100, deadline=None)
@given(
    st.integers(1, 4).flatmap(
        lambda c: st.tuples(
            arrays(np.float64, st.tuples(st.integers(1, 15), st.just(c)), elements=FLOATS),
            arrays(np.float64, st.tuples(st.integers(1, 15), st.just(c)), elements=FLOATS),
        )
    ),
    st.floats(1e-6, 1e3),
)
def test_indices_in_unit_interval(pair, c):
    cur, ref = pair
    for g in (euclidean_index(cur, ref, c), time_warping_index(cur, ref, c)):
        assert 0.0 < g <= 1.0


@pytest.mark.parametrize("bad_c", [0.0, -1.0, float("nan"), float("inf")])
def test_non_positive_c_rejected(bad_c):
    ref = np.zeros((2, 1))
    with pytest.raises(ValueError, match="c must be"):
        euclidean_index(ref, ref, bad_c)
    with pytest.raises(ValueError, match="c must be"):
        time_warping_index(ref, ref, bad_c)


def test_bad_inputs_rejected():
    with pytest.raises(ValueError, match="NaN"):
        dtw_distance([0.0, np.nan], [0.0])
    with pytest.raises(ValueError, match="non-empty 1-D"):
        dtw_distance([], [0.0])
    with pytest.raises(ValueError, match="window"):
        dtw_distance([0.0], [0.0], window=-1)
    with pytest.raises(ValueError, match="backend"):
        dtw_distance([0.0], [0.0], backend="c")
    with pytest.raises(ValueError, match="same number of channels"):
        dtw_channel_sum(np.zeros((2, 2)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="same channels"):
        euclidean_index(np.zeros((2, 2)), np.zeros((2, 3)), 1.0)
    with pytest.raises(ValueError, match="current contains NaN"):
        euclidean_index(np.full((2, 1), np.nan), np.zeros((2, 1)), 1.0)
    with pytest.raises(ValueError, match="n_samples >= 1"):
        time_warping_index(np.zeros((0, 1)), np.zeros((2, 1)), 1.0)
