"""Tests of reward_shaping.rsst: Algorithm 1 (RSST) scores, change points, the stream."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.signal import find_peaks

from benchmarks.shaping_rsst import SIGNAL_KINDS, match_change_points, rsst_accuracy
from reward_shaping._rsst_numba import _events_channels, _find_peaks_into, _hankel_decompositions
from reward_shaping.rsst import (
    DEFAULT_NOISE_FLOOR,
    RSSTStream,
    _RSSTBank,
    change_points,
    min_length,
    n_essential,
    normalise_scores,
    rsst_raw_scores,
    rsst_scores,
    rsst_scores_reference,
    scored_range,
)

# Windows of Table I (simulation and real robot) plus odd shapes: w < n, w = n, w > n, n = 1.
WINDOWS = [(10, 10), (8, 8), (6, 6), (8, 6), (8, 4), (16, 4), (20, 10), (14, 14), (4, 12), (3, 1)]
SETTINGS = settings(
    max_examples=20,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)


def _random_signal(rng: np.random.Generator, n_samples: int, kind: int) -> np.ndarray:
    """White noise, a random walk, or a noisy step train, with a random offset and scale."""
    if kind == 0:
        x = rng.standard_normal(n_samples)
    elif kind == 1:
        x = np.cumsum(rng.standard_normal(n_samples))
    else:
        x = np.repeat(rng.normal(0, 3, n_samples // 20 + 1), 20)[:n_samples]
        x = x + 0.1 * rng.standard_normal(n_samples)
    return rng.uniform(0.1, 10.0) * x + rng.uniform(-50.0, 50.0)


# ------------------------------------------------------------------ fast == reference


@pytest.mark.parametrize("w,n", WINDOWS)
@pytest.mark.parametrize("centre", [True, False])
def test_scores_match_reference_on_random_signals(w: int, n: int, centre: bool) -> None:
    rng = np.random.default_rng([w, n, centre])
    for kind in range(3):
        x = _random_signal(rng, 100, kind)
        fast = rsst_scores(x, w, n, centre=centre)
        ref = rsst_scores_reference(x, w, n, centre=centre)
        np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-9)
        assert fast.max() == pytest.approx(1.0)  # the largest score is its own local maximum


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    n_samples=st.integers(40, 150),
    window=st.sampled_from(WINDOWS),
    kind=st.integers(0, 2),
    noise_floor=st.sampled_from([0.0, 0.05, 0.3]),
)
def test_scores_match_reference_property(
    seed: int, n_samples: int, window: tuple[int, int], kind: int, noise_floor: float
) -> None:
    w, n = window
    rng = np.random.default_rng(seed)
    x = _random_signal(rng, max(n_samples, min_length(w, n)), kind)
    fast = rsst_scores(x, w, n, noise_floor=noise_floor)
    ref = rsst_scores_reference(x, w, n, noise_floor=noise_floor)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-9)


def test_kernel_singular_values_vectors_and_step3_count() -> None:
    """The Gram/QL kernel against np.linalg.svd on every Hankel matrix of a random signal."""
    rng = np.random.default_rng(3)
    x = rng.standard_normal(80)
    for w, n in [(10, 10), (8, 4), (4, 12)]:
        n_mats = x.size - w - n + 2
        U, S, L = _hankel_decompositions(x, 0, n_mats, w, n, True)
        for k in range(n_mats):
            hankel = np.lib.stride_tricks.sliding_window_view(x, w)[k : k + n].T
            hankel = hankel - hankel.mean(axis=0)
            u, s, _ = np.linalg.svd(hankel, full_matrices=False)
            # from a Gram matrix: relative accuracy ~1e-12 for s_i >> sqrt(eps) s_1, and the
            # (here exactly 0, centred columns lose one rank) smallest ones to ~sqrt(eps) s_1
            big = s > 1e-4 * s[0]
            np.testing.assert_allclose(S[k][big], s[big], rtol=1e-10)
            np.testing.assert_allclose(S[k], s, rtol=0, atol=1e-7 * s[0])
            assert L[k] == n_essential(s)
            overlap = np.abs(np.sum(u.T * U[k], axis=1))  # same vectors up to sign
            np.testing.assert_allclose(overlap[: L[k]], 1.0, atol=1e-12)


def _same_decompositions(a, b, offset: int = 0) -> bool:
    """Bit-for-bit equal S, L and essential rows of U; b holds a's matrices from ``offset``."""
    (Ua, Sa, La), (Ub, Sb, Lb) = a, b
    part = slice(offset, offset + Lb.size)
    if not (np.array_equal(Sa[part], Sb) and np.array_equal(La[part], Lb)):
        return False
    return all(np.array_equal(Ua[offset + k, : Lb[k]], Ub[k, : Lb[k]]) for k in range(Lb.size))


@pytest.mark.parametrize("centre", [True, False])
@pytest.mark.parametrize("w,n", [(10, 10), (8, 4), (4, 12), (6, 6), (3, 1)])
def test_kernel_result_does_not_depend_on_its_partner(w: int, n: int, centre: bool) -> None:
    """The QL sweeps of two matrices run interleaved: every pairing gives the same bits."""
    rng = np.random.default_rng([w, n])
    spikes = np.zeros(90)
    spikes[[20, 47, 48, 70]] = [1.0, -2.0, 2.0, 1.0]  # sparse Gram matrices (zero rows)
    signals = [
        rng.standard_normal(90),
        np.repeat(rng.integers(0, 3, 10).astype(float), 9),  # ties, flat stretches
        spikes,
        np.r_[np.zeros(30), np.ones(30), 3.0 + rng.standard_normal(30)],
    ]
    for x in signals:
        n_mats = x.size - w - n + 2
        whole = _hankel_decompositions(x, 0, n_mats, w, n, centre)
        assert whole[2].max() > 0
        for start in (1, 2, 3):  # shifts which matrices share the QL sweeps
            part = _hankel_decompositions(x, start, n_mats - start, w, n, centre)
            assert _same_decompositions(whole, part, start)
        for k in (0, 5, n_mats - 1):  # alone
            assert _same_decompositions(whole, _hankel_decompositions(x, k, k + 1, w, n, centre), k)


# ------------------------------------------------------------------ the interpretation choices


@pytest.mark.parametrize(
    "spectrum,expected",
    [
        ([3.0, 1.0, 1.0, 1.0], 1),  # mean 1.5: only the first segment is steeper than 45 deg
        ([2.0, 2.0, 0.1, 0.1], 2),  # mean 1.05
        ([1.0, 1.0, 1.0, 1.0], 4),  # every segment exactly at 45 deg counts
        ([5.0, 0.0, 0.0], 1),  # rank one
        ([4.0, 3.0, 2.0, 1.0, 0.0], 3),  # mean 2: s_3 = 2 >= mean counts
        ([0.0, 0.0, 0.0], 0),  # the zero matrix has no subspace
    ],
)
def test_step3_tangent_rule(spectrum: list[float], expected: int) -> None:
    assert n_essential(np.array(spectrum)) == expected
    # same count on the normalised accumulated-sum curve: slopes >= 1 (angle >= pi/4)
    s = np.array(spectrum)
    if s.sum() > 0:
        slopes = np.diff(np.r_[0.0, np.cumsum(s)] / s.sum()) * s.size
        assert int(np.sum(slopes >= 1.0)) == expected


def test_step3_keeps_a_cluster_of_equal_singular_values_whole() -> None:
    # mean = 1 - 5e-13: the cut after s_2 = 1 would split the pair (1, 1 - 1e-12)
    assert n_essential(np.array([1.5, 1.0, 1.0 - 1e-12, 0.5 - 1e-12])) == 3
    assert n_essential(np.array([1.5, 1.0, 1.0 - 1e-6, 0.5 - 1e-6])) == 2  # distinct values


@pytest.mark.parametrize("seed", range(3))
def test_degenerate_spectra_match_reference(seed: int) -> None:
    """Quantised and periodic signals have exactly equal singular values (arbitrary vectors)."""
    rng = np.random.default_rng(seed)
    coarse = np.round(3.0 * _random_signal(rng, 120, seed % 3) / 50.0)
    pulses = np.r_[np.tile([1.0, 0.0, 0.0, 0.0], 20), np.tile([1.0, 0.0, 0.0], 20)]
    for x, (w, n) in [(coarse, (6, 6)), (coarse, (10, 10)), (pulses, (8, 8)), (pulses, (12, 6))]:
        for centre in (True, False):
            np.testing.assert_allclose(
                rsst_scores(x, w, n, centre=centre),
                rsst_scores_reference(x, w, n, centre=centre),
                rtol=0,
                atol=1e-9,
            )


def test_flat_past_gives_change_score_one_and_eq11_windows() -> None:
    """Before a clean step the past is flat: l_p = 0, cs = 1, x_hat = 1, x_tilde = Eq. (11)."""
    w, n, s = 10, 10, 60
    x = np.r_[np.zeros(s), np.ones(60)]
    raw = rsst_raw_scores(x, w, n)
    for lead in (1, 2, 3, 5):
        t = s - lead
        q = (w - lead) / w  # fraction of ones in x[t : t + w]; x[t - w : t] is all zeros
        assert raw[t] == pytest.approx(q * q * (1.0 - q), rel=1e-12)  # |dmu| * |dvar|
    # at t = s both sequences are constant: no variance change, Eq. (11) is 0
    assert raw[s] == 0.0


def test_stationary_signals_have_no_change_points() -> None:
    t = np.arange(300)
    for x in (np.sin(2 * np.pi * t / 17), 0.3 * t - 5, np.exp(-t / 200) * np.cos(t / 3)):
        assert change_points(rsst_scores(x, 10, 10), min_separation=20).size == 0
    assert not rsst_scores(np.full(100, 3.3), 10, 10).any()


def test_uncentred_scores_depend_on_offset_centred_do_not() -> None:
    rng = np.random.default_rng(5)
    x = np.r_[np.zeros(80), np.ones(80)] + 0.05 * rng.standard_normal(160)
    raw = rsst_raw_scores(x, 8, 8)
    raw_shifted = rsst_raw_scores(x + 100.0, 8, 8)
    np.testing.assert_allclose(raw_shifted, raw, rtol=1e-6, atol=1e-9 * raw.max())
    literal = rsst_raw_scores(x, 8, 8, centre=False)
    literal_shifted = rsst_raw_scores(x + 100.0, 8, 8, centre=False)
    assert literal_shifted.max() < 0.1 * literal.max()  # the DC direction dominates


def test_scale_by_power_of_two_is_exact_and_affine_is_close() -> None:
    rng = np.random.default_rng(6)
    x = _random_signal(rng, 200, 2)
    s = rsst_scores(x, 10, 10)
    for k in (-3, 1, 7):
        assert np.array_equal(rsst_scores(np.ldexp(x, k), 10, 10), s)
    assert np.array_equal(rsst_scores(-x, 10, 10), s)  # negation is exact too
    np.testing.assert_allclose(rsst_scores(0.37 * x - 12.5, 10, 10), s, rtol=0, atol=1e-9)


def test_edges_are_zero_and_scores_in_unit_interval() -> None:
    rng = np.random.default_rng(7)
    x = rng.standard_normal(100)
    for w, n in [(10, 10), (16, 4), (4, 12)]:
        start, stop = scored_range(x.size, w, n)
        assert (start, stop) == (w + n - 1, x.size - max(n, w - 1))
        s = rsst_scores(x, w, n)
        assert s.shape == x.shape
        assert not s[:start].any() and not s[stop:].any()
        assert s.min() >= 0.0 and s.max() <= 1.0


def test_minimum_length_boundary() -> None:
    for w, n in [(10, 10), (16, 4), (4, 12), (2, 1)]:
        need = min_length(w, n)
        assert need == w + n + max(n, w - 1)
        x = np.arange(need, dtype=float) ** 2
        raw = rsst_raw_scores(x, w, n)
        assert np.count_nonzero(raw[w + n - 1 : w + n]) <= 1  # exactly one scored sample
        with pytest.raises(ValueError, match=rf"x has {need - 1} samples.*w={w}, n={n}"):
            rsst_scores(x[:-1], w, n)


def test_step7_normalisation_and_noise_floor() -> None:
    w, n = 5, 5  # neighbourhood |tau - t| <= 9
    raw = np.zeros(100)
    raw[20], raw[50], raw[80] = 1.0, 0.5, 0.01
    raw[25] = 0.4  # within 9 samples of the peak at 20
    literal = normalise_scores(raw, w, n, noise_floor=0.0)
    assert literal[20] == 1.0 and literal[50] == 1.0 and literal[80] == 1.0
    assert literal[25] == pytest.approx(0.4)
    floored = normalise_scores(raw, w, n)  # default floor 0.05 of the largest, 1.0
    assert floored[50] == 1.0
    assert floored[80] == pytest.approx(0.01 / DEFAULT_NOISE_FLOOR)
    assert change_points(floored, min_separation=w + n).tolist() == [20, 50]
    assert change_points(literal, min_separation=w + n).tolist() == [20, 50, 80]
    assert not normalise_scores(np.zeros(30), w, n).any()


def test_change_points_threshold_and_separation() -> None:
    scores = np.zeros(60)
    scores[[10, 14, 30, 45]] = [0.9, 1.0, 0.45, 0.6]
    assert change_points(scores).tolist() == [10, 14, 45]
    assert change_points(scores, threshold=0.4).tolist() == [10, 14, 30, 45]
    assert change_points(scores, min_separation=10).tolist() == [14, 45]
    assert change_points(scores, threshold=1.0).tolist() == [14]
    assert change_points(np.zeros(10)).dtype == np.intp


def _peaks(x: np.ndarray, threshold: float, distance: int) -> np.ndarray | None:
    """_find_peaks_into as find_peaks would be called; None where it defers to scipy."""
    size = x.size // 2 + 1
    peaks, heights, scratch = (
        np.empty(size, np.int64),
        np.empty(size),
        np.empty((2, size), np.int64),
    )
    count = _find_peaks_into(x, x.size, threshold, distance, peaks, heights, scratch)
    return None if count < 0 else peaks[:count]


def _check_peaks(x: np.ndarray, threshold: float, distance: int) -> bool:
    """Assert the transcription equals find_peaks, or defers only where equal peaks compete."""
    ours = _peaks(x, threshold, distance)
    if ours is not None:
        assert np.array_equal(ours, find_peaks(x, height=threshold, distance=distance)[0])
        return True
    candidates, props = find_peaks(x, height=threshold)
    h = props["peak_heights"]
    close = np.abs(candidates[:, None] - candidates[None, :]) < distance
    assert np.any(close & (h[:, None] == h[None, :]) & ~np.eye(h.size, dtype=bool))
    return False


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    n_samples=st.integers(0, 120),
    levels=st.integers(2, 12),
    threshold=st.sampled_from([0.05, 0.3, 0.5, 1.0]),
    distance=st.integers(1, 25),
)
def test_find_peaks_transcription_matches_scipy(
    seed: int, n_samples: int, levels: int, threshold: float, distance: int
) -> None:
    """Quantised signals: plateaus, equal heights."""
    rng = np.random.default_rng(seed)
    x = rng.integers(0, levels, n_samples) / (levels - 1)
    x[rng.random(n_samples) < 0.3] = 0.0
    _check_peaks(x, threshold, distance)


def test_find_peaks_transcription_on_real_scores() -> None:
    """Separations up to w + n never see equal peaks on noisy signals; wider ones may (two
    local maxima of x_s = 1 within the separation), where scipy decides."""
    rng = np.random.default_rng(5)
    deferred = 0
    for kind in range(3):
        scores = rsst_scores(_random_signal(rng, 400, kind), 10, 10)
        for distance in (1, 5, 20):
            assert _check_peaks(scores, 0.5, distance)
        deferred += not _check_peaks(scores, 0.5, 60)
    assert deferred > 0


def test_bank_events_ask_scipy_where_equal_peaks_compete() -> None:
    bank = _RSSTBank([(5, 5), (5, 5)])
    bank.extend(np.zeros((60, 2)))
    raw = np.zeros(60)
    raw[[20, 24, 45]] = [1.0, 1.0, 0.7]  # 20 and 24: equal maxima closer than w + n = 10
    bank._raw[0, :60] = raw
    bank._raw[1, :60] = 0.5 * raw[::-1]
    seps = np.array([10, 3], np.int64)
    _, _, inexact = _events_channels(
        bank._raw, 60, bank.ws, bank.ns, bank.noise_floor, 0.5, seps, np.zeros((2, 60))
    )
    assert inexact.tolist() == [True, False]
    times, channels = bank.events(0.5, seps)
    expected = sorted(
        (int(t), c)
        for c, r in enumerate(bank.raw_scores())
        for t in change_points(normalise_scores(r, 5, 5), min_separation=int(seps[c]))
    )
    assert list(zip(times.tolist(), channels.tolist(), strict=True)) == expected
    assert 20 in times[channels == 0] or 24 in times[channels == 0]


# ------------------------------------------------------------------ synthetic accuracy


@pytest.mark.parametrize(
    "kind,noise,min_precision,min_recall",
    [
        ("step", 0.0, 0.98, 0.98),
        ("step", 0.05, 0.98, 0.98),
        ("step", 0.1, 0.98, 0.98),
        ("ramp", 0.0, 0.98, 0.8),
        ("ramp", 0.05, 0.9, 0.9),
        # known weak spot: Eq. (11) sees a mean change all along a noisy ramp, so noise bumps
        # inside ramps pass the floor (see benchmarks/shaping_rsst.py for the figures)
        ("ramp", 0.1, 0.6, 0.9),
        ("frequency", 0.0, 0.98, 0.98),
        ("frequency", 0.05, 0.98, 0.98),
        ("frequency", 0.1, 0.95, 0.98),
    ],
)
def test_change_points_within_w_of_true_ones(
    kind: str, noise: float, min_precision: float, min_recall: float
) -> None:
    """50 seeded signals of 400 samples, 4 change points each, w = n = 10, +-w tolerance."""
    precision, recall = rsst_accuracy(50, noise=noise, kinds=(kind,))[kind]
    assert precision >= min_precision
    assert recall >= min_recall


def test_match_change_points_is_one_to_one() -> None:
    assert match_change_points(np.array([10, 12, 50]), np.array([11, 40]), 5) == (1, 3, 2)
    assert match_change_points(np.array([]), np.array([11]), 5) == (0, 0, 1)
    x, changes = SIGNAL_KINDS["step"](np.random.default_rng(0))
    assert x.shape == (400,) and changes.size == 4 and np.all(np.diff(changes) >= 40)


# ------------------------------------------------------------------ incremental computation


def _feed(stream: RSSTStream, x: np.ndarray, sizes: list[int]) -> list[np.ndarray]:
    """Extend chunk by chunk; return the scores after each chunk."""
    out, pos = [], 0
    for size in sizes:
        stream.extend(x[pos : pos + size])
        pos += size
        out.append(stream.scores())
    stream.extend(x[pos:])
    out.append(stream.scores())
    return out


@pytest.mark.parametrize("chunk", [1, 3, 19, 120, 1000])
@pytest.mark.parametrize("w,n", [(10, 10), (16, 4), (4, 12), (8, 6)])
def test_stream_equals_offline_exactly(chunk: int, w: int, n: int) -> None:
    rng = np.random.default_rng([chunk, w, n])
    x = _random_signal(rng, 241, 2)
    stream = RSSTStream(w, n)
    pos = 0
    while pos < x.size:
        new = stream.extend(x[pos : pos + chunk])
        pos = min(pos + chunk, x.size)
        assert new >= 0
        if chunk == 1 and pos % 10 and pos < x.size:
            continue  # one-sample chunks: check every 10th prefix
        if pos >= min_length(w, n):
            assert np.array_equal(stream.scores(), rsst_scores(x[:pos], w, n))
            assert np.array_equal(stream.raw_scores(), rsst_raw_scores(x[:pos], w, n))
            assert stream.n_final == pos - max(n, w - 1)
        else:
            assert not stream.scores().any() and stream.scores().size == pos
            assert stream.n_final == 0
    assert stream.n_samples == x.size
    np.testing.assert_array_equal(stream.samples(), x)


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    sizes=st.lists(st.integers(0, 60), min_size=1, max_size=12),
    window=st.sampled_from(WINDOWS),
    centre=st.booleans(),
)
def test_stream_equals_offline_for_any_chunking(
    seed: int, sizes: list[int], window: tuple[int, int], centre: bool
) -> None:
    w, n = window
    x = _random_signal(np.random.default_rng(seed), 300, seed % 3)
    stream = RSSTStream(w, n, centre=centre, noise_floor=0.1)
    final = _feed(stream, x, sizes)[-1]
    assert np.array_equal(final, rsst_scores(x, w, n, centre=centre, noise_floor=0.1))


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    sizes=st.lists(st.integers(0, 70), min_size=1, max_size=10),
    centre=st.booleans(),
)
def test_bank_of_channels_equals_offline_per_channel(
    seed: int, sizes: list[int], centre: bool
) -> None:
    """Channels of different windows fed together; each row is its channel's offline result."""
    windows = [(10, 10), (16, 4), (4, 12), (3, 1), (8, 6)]
    rng = np.random.default_rng(seed)
    trace = np.column_stack([_random_signal(rng, 260, c % 3) for c in range(len(windows))])
    bank = _RSSTBank(windows, centre=centre, noise_floor=0.1)
    pos = 0
    for size in [*sizes, trace.shape[0]]:
        new = bank.extend(trace[pos : pos + size])
        pos = min(pos + size, trace.shape[0])
        assert bank.n_samples == pos and new.shape == (len(windows),)
        raw, scores = bank.raw_scores(), bank.scores()
        times, channels = bank.events(0.5, np.array([w + n for w, n in windows]))
        expected = []
        for c, (w, n) in enumerate(windows):
            if pos < min_length(w, n):
                assert not raw[c].any() and not scores[c].any()
                continue
            x = trace[:pos, c]
            assert np.array_equal(raw[c], rsst_raw_scores(x, w, n, centre=centre))
            s = rsst_scores(x, w, n, centre=centre, noise_floor=0.1)
            assert np.array_equal(scores[c], s)
            expected += [(int(t), c) for t in change_points(s, min_separation=w + n)]
        assert list(zip(times.tolist(), channels.tolist(), strict=True)) == sorted(expected)


def test_stream_reset_and_bounded_memory() -> None:
    rng = np.random.default_rng(9)
    stream = RSSTStream(10, 10)
    capacities = []
    for episode in range(6):
        stream.reset()
        assert stream.n_samples == 0 and stream.scores().size == 0
        x = _random_signal(rng, 500, episode % 3)
        for chunk in np.array_split(x, 25):
            stream.extend(chunk)
            assert stream._L.size <= 10 + 1 + chunk.size  # only the latest decompositions
        assert np.array_equal(stream.scores(), rsst_scores(x, 10, 10))
        capacities.append(stream._x.size)
    assert len(set(capacities)) == 1  # no growth across episodes


def test_stream_accepts_scalars_and_empty_chunks() -> None:
    x = np.r_[np.zeros(40), np.ones(40)]
    stream = RSSTStream(6, 6)
    assert stream.extend([]) == 0
    for value in x:
        stream.extend(float(value))
    assert np.array_equal(stream.scores(), rsst_scores(x, 6, 6))


# ------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    "w,n,name",
    [
        (0, 5, "w"),
        (-3, 5, "w"),
        (1, 5, "w"),
        (2.5, 5, "w"),
        (10.0, 5, "w"),
        (True, 5, "w"),
        ("8", 5, "w"),
        (8, 0, "n"),
        (8, -1, "n"),
        (8, 4.0, "n"),
        (8, None, "n"),
    ],
)
def test_bad_windows_raise_naming_the_argument(w: object, n: object, name: str) -> None:
    x = np.zeros(100)
    with pytest.raises(ValueError, match=rf"^{name} must be an integer >= \d"):
        rsst_scores(x, w, n)
    with pytest.raises(ValueError, match=rf"^{name} must be an integer"):
        RSSTStream(w, n)
    with pytest.raises(ValueError, match=rf"^{name} must be an integer"):
        rsst_scores_reference(x, w, n)


@pytest.mark.parametrize(
    "x,pattern",
    [
        (np.zeros((50, 2)), r"x must be a 1-D array of floats, shape \(n_samples,\); got shape"),
        (np.float64(1.0), r"x must be a 1-D array"),
        (np.r_[np.zeros(40), np.nan], r"x must be finite; found NaN or inf at sample 40"),
        (np.r_[np.inf, np.zeros(40)], r"x must be finite; .* sample 0"),
        (np.zeros(40, dtype=complex), r"x must be real-valued"),
        (np.array(["a"] * 40), r"x must be a 1-D array of floats"),
        (np.zeros(29), r"x has 29 samples but windows w=10, n=10 need at least 30"),
    ],
)
def test_bad_signals_raise_naming_the_argument(x: np.ndarray, pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        rsst_scores(x, 10, 10)


def test_other_bad_arguments() -> None:
    x = np.zeros(100)
    with pytest.raises(ValueError, match=r"noise_floor must be in \[0, 1\]"):
        rsst_scores(x, 10, 10, noise_floor=1.5)
    with pytest.raises(ValueError, match="noise_floor must be a real number"):
        RSSTStream(10, 10, noise_floor="high")
    with pytest.raises(ValueError, match=r"threshold must be in \(0, 1\]"):
        change_points(x, threshold=0.0)
    with pytest.raises(ValueError, match="min_separation must be an integer >= 1"):
        change_points(x, min_separation=0)
    with pytest.raises(ValueError, match="scores must be a 1-D array"):
        change_points(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="raw must be non-negative"):
        normalise_scores(-np.ones(40), 5, 5)
    with pytest.raises(ValueError, match=r"x too large: the Eq. \(11\) filter"):
        rsst_scores(np.r_[np.zeros(50), np.full(50, 1e120)], 10, 10)
    stream = RSSTStream(10, 10)
    with pytest.raises(ValueError, match=r"samples must be a 1-D array"):
        stream.extend(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"samples must be finite; found NaN or inf at sample 2"):
        stream.extend([0.0, 1.0, np.nan])
    assert stream.n_samples == 0  # a rejected chunk leaves the stream unchanged
    stream.extend(np.zeros(50))
    with pytest.raises(ValueError, match="samples too large"):
        stream.extend(np.full(50, 1e120))
    assert stream.n_samples == 50
    stream.extend(np.ones(20))
    assert np.array_equal(stream.scores(), rsst_scores(np.r_[np.zeros(50), np.ones(20)], 10, 10))
