"""Tests of reward_shaping.pts: Table I configs, the PTS, its invariances, IncrementalPTS."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from benchmarks.shaping_rsst import sit_up_like_trace
from reward_shaping.pts import (
    SITUP_PTS_CONFIG,
    SITUP_PTS_CONFIG_REAL,
    WALK_PTS_CONFIG,
    WALK_PTS_CONFIG_REAL,
    ChannelConfig,
    IncrementalPTS,
    PTSConfig,
    phase_transfer_events,
    phase_transfer_sequence,
)

SETTINGS = settings(
    max_examples=15,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)


def _rows(config: PTSConfig) -> list[tuple[int, int, str]]:
    return [(ch.w, ch.n, ch.label) for ch in config.channels]


# ------------------------------------------------------------------ Table I


def test_table1_simulation_configs() -> None:
    # Table I, "simulation" side of each "real / simulation" pair, in the table's row order.
    assert _rows(SITUP_PTS_CONFIG) == [
        (8, 8, "0"),  # left arm force x
        (6, 6, "1"),  # right arm force x
        (8, 8, "2"),  # left leg force x
        (8, 6, "3"),  # right leg force x
        (10, 10, "4"),  # left leg hip pitch encoder
        (10, 10, "5"),  # right leg hip pitch encoder
        (10, 10, "6"),  # left arm shoulder pitch encoder
        (10, 10, "7"),  # right arm shoulder pitch encoder
        (10, 10, "8"),  # torso pitch encoder
        (8, 4, "a"),  # head inertial pitch
        (16, 4, "b"),  # head inertial gyro y
    ]
    assert _rows(WALK_PTS_CONFIG) == [
        (8, 6, "0"),  # torso roll encoder
        (8, 6, "1"),  # right leg hip pitch encoder
        (8, 6, "2"),  # left leg hip pitch encoder
        (8, 6, "3"),  # right leg hip roll encoder
        (8, 6, "4"),  # left leg hip roll encoder
        (8, 8, "5"),  # left leg force z
        (8, 8, "6"),  # right leg force z
    ]
    assert SITUP_PTS_CONFIG.names[0] == "left arm force x"
    assert WALK_PTS_CONFIG.names[-1] == "right leg force z"


def test_table1_real_robot_configs() -> None:
    assert [(w, n) for w, n, _ in _rows(SITUP_PTS_CONFIG_REAL)] == [
        (8, 8), (6, 6), (8, 8), (8, 8), (10, 4), (10, 10), (10, 4), (10, 10), (10, 10),
        (8, 4), (16, 4),
    ]  # fmt: skip
    assert [(w, n) for w, n, _ in _rows(WALK_PTS_CONFIG_REAL)] == [
        (10, 10), (20, 10), (16, 16), (16, 16), (14, 14), (8, 8), (8, 8),
    ]  # fmt: skip
    assert SITUP_PTS_CONFIG_REAL.labels == SITUP_PTS_CONFIG.labels
    assert WALK_PTS_CONFIG_REAL.labels == WALK_PTS_CONFIG.labels


def test_config_helpers() -> None:
    cfg = PTSConfig.default(12)
    assert cfg.labels == tuple(str(i) for i in range(12))
    assert all((ch.w, ch.n) == (10, 10) for ch in cfg.channels)
    assert cfg.n_channels == 12 and cfg.min_length == 30 and cfg.separation(3) == 20
    assert SITUP_PTS_CONFIG.min_length == 35  # head gyro: 16 + 4 + 15
    assert SITUP_PTS_CONFIG.separation(10) == 20
    assert dataclasses.replace(cfg, min_separation=7).separation(0) == 7
    rows = PTSConfig.from_rows([(8, 4, "x", "first"), [6, 6, "y"]], threshold=0.6)
    assert rows.channels == (ChannelConfig(8, 4, "x", "first"), ChannelConfig(6, 6, "y"))
    assert rows.threshold == 0.6
    assert PTSConfig([ChannelConfig(8, 8, "z")]).channels == (ChannelConfig(8, 8, "z"),)
    assert hash(SITUP_PTS_CONFIG) == hash(dataclasses.replace(SITUP_PTS_CONFIG))


# ------------------------------------------------------------------ the sequence


def _steps(n_samples: int, times: list[list[int]], sizes: list[float] | None = None) -> np.ndarray:
    """Trace whose channel c steps up by ``sizes[c]`` at each sample of ``times[c]``."""
    t = np.arange(n_samples)
    cols = []
    for c, ts in enumerate(times):
        size = 1.0 if sizes is None else sizes[c]
        cols.append(size * sum((t >= s).astype(float) for s in ts))
    return np.column_stack(cols)


def test_sequence_orders_labels_by_time() -> None:
    trace = _steps(300, [[150], [60, 240], [100]])
    events = phase_transfer_events(trace)
    assert [label for _, label in events] == ["1", "2", "0", "1"]
    for (t, _), true in zip(events, [60, 100, 150, 240], strict=True):
        assert abs(t - true) <= 10
    assert phase_transfer_sequence(trace) == ["1", "2", "0", "1"]
    cfg = PTSConfig.from_rows([(8, 8, "a"), (6, 6, "b"), (10, 4, "c")])
    assert phase_transfer_sequence(trace, cfg) == ["b", "c", "a", "b"]


def test_ties_broken_by_channel_order_not_label() -> None:
    trace = _steps(200, [[100], [100], [60]])
    cfg = PTSConfig.from_rows([(8, 8, "z"), (8, 8, "a"), (8, 8, "m")])
    events = phase_transfer_events(trace, cfg)
    assert [label for _, label in events] == ["m", "z", "a"]
    assert events[1][0] == events[2][0]  # same sample: column 0 before column 1


def test_flat_and_stationary_channels_give_no_labels() -> None:
    t = np.arange(300)
    trace = np.column_stack([np.full(300, 2.0), np.sin(t / 4.0), (t >= 150).astype(float)])
    assert phase_transfer_sequence(trace) == ["2"]


def _noisy_steps(seed: int) -> np.ndarray:
    """Three channels with well-separated steps, ramps and a pulse, plus seeded noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(320)
    ramp = np.clip((t - 130) / 40.0, 0.0, 1.0)
    trace = np.column_stack(
        [
            1.5 * (t >= 70) - 2.0 * (t >= 250),
            3.0 * ramp,
            (t >= 200) & (t < 280),
        ]
    ).astype(float)
    return trace + 0.02 * rng.standard_normal(trace.shape)


@SETTINGS
@given(
    seed=st.integers(0, 10),
    channel=st.integers(0, 2),
    log_a=st.floats(-2.0, 2.0),
    sign=st.sampled_from([1.0, 1.0, -1.0]),
    b=st.floats(-1000.0, 1000.0),
)
def test_sequence_invariant_under_affine_change_of_a_channel(
    seed: int, channel: int, log_a: float, sign: float, b: float
) -> None:
    """x -> a x + b with |a| in [0.01, 100] of either sign and |b| <= 1000."""
    trace = _noisy_steps(seed)
    expected = phase_transfer_sequence(trace)
    assert len(expected) >= 5  # not vacuous
    changed = trace.copy()
    changed[:, channel] = sign * 10.0**log_a * trace[:, channel] + b
    assert phase_transfer_sequence(changed) == expected


def _warp(n_samples: int, slopes: list[float]) -> np.ndarray:
    """Monotone piecewise-linear map of [0, 1] onto itself with the given relative slopes."""
    knots = np.linspace(0.0, 1.0, len(slopes) + 1)
    values = np.r_[0.0, np.cumsum(slopes)] / np.sum(slopes)
    return np.interp(np.linspace(0.0, 1.0, n_samples), knots, values)


def _step_channels(u: np.ndarray) -> np.ndarray:
    """Piecewise-constant channels of continuous time u in [0, 1] (warp-proof shapes)."""
    return np.column_stack(
        [
            1.0 * (u >= 0.22) - 0.5 * (u >= 0.7),
            2.0 * (u >= 0.45),
            -1.0 * (u >= 0.33) + 3.0 * (u >= 0.85),
        ]
    )


@SETTINGS
@given(
    slopes=st.lists(st.floats(0.6, 1.6), min_size=2, max_size=6),
    n_samples=st.integers(260, 420),
)
def test_sequence_invariant_under_monotone_time_warp(slopes: list[float], n_samples: int) -> None:
    """Changes stay >= 2 (w + n) samples apart after warping, so their order is kept."""
    plain = phase_transfer_sequence(_step_channels(np.linspace(0.0, 1.0, 300)))
    assert plain == ["0", "2", "1", "0", "2"]  # at u = 0.22, 0.33, 0.45, 0.7, 0.85
    assert phase_transfer_sequence(_step_channels(_warp(n_samples, slopes))) == plain


# ------------------------------------------------------------------ incremental == offline


def _sit_up_trace(seed: int, n_samples: int = 241) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cols = [np.roll(sit_up_like_trace(n_samples, rng), 7 * c) for c in range(11)]
    return np.column_stack(cols) * np.linspace(0.5, 2.0, 11) - np.arange(11)


@pytest.mark.parametrize("chunk", [1, 5, 17, 120, 500])
def test_incremental_equals_offline_on_every_prefix(chunk: int) -> None:
    trace = _sit_up_trace(chunk)
    pts = IncrementalPTS(SITUP_PTS_CONFIG, 11)
    pts.extend(trace[:1])  # reset() returns one sample
    pos, checks = 1, 0
    while pos < trace.shape[0]:
        pts.extend(trace[pos : pos + chunk])
        pos = min(pos + chunk, trace.shape[0])
        if pos >= SITUP_PTS_CONFIG.min_length and (chunk > 5 or pos % 23 == 0):
            checks += 1
            assert pts.sequence() == phase_transfer_sequence(trace[:pos], SITUP_PTS_CONFIG)
            assert pts.events() == phase_transfer_events(trace[:pos], SITUP_PTS_CONFIG)
    assert pts.n_samples == trace.shape[0] and checks >= 1
    assert pts.sequence() == phase_transfer_sequence(trace, SITUP_PTS_CONFIG)
    assert len(pts.sequence()) > 11


@SETTINGS
@given(sizes=st.lists(st.integers(0, 80), min_size=1, max_size=8), seed=st.integers(0, 100))
def test_incremental_equals_offline_for_any_chunking(sizes: list[int], seed: int) -> None:
    trace = _noisy_steps(seed)
    pts = IncrementalPTS(None, 3)
    pos = 0
    for size in sizes:
        pts.extend(trace[pos : pos + size])
        pos += size
    pts.extend(trace[pos:])
    assert pts.sequence() == phase_transfer_sequence(trace)


def test_incremental_short_prefix_has_only_channels_that_fit() -> None:
    cfg = PTSConfig.from_rows([(4, 4, "s"), (16, 16, "L")])  # min lengths 12 and 48
    trace = _steps(46, [[20], [20]])
    pts = IncrementalPTS(cfg, 2)
    pts.extend(trace)
    assert pts.sequence() == ["s"]
    with pytest.raises(ValueError, match=r"channel 1 \(label 'L', w=16, n=16\) needs at least 48"):
        phase_transfer_sequence(trace, cfg)
    pts.reset()
    assert pts.sequence() == [] and pts.n_samples == 0


def test_incremental_reset_starts_a_new_episode() -> None:
    pts = IncrementalPTS(WALK_PTS_CONFIG, 7)
    rng = np.random.default_rng(4)
    for episode in range(3):
        pts.reset()
        trace = np.cumsum(rng.standard_normal((150 + 40 * episode, 7)), axis=0)
        for chunk in np.array_split(trace, 6):
            pts.extend(chunk)
        assert pts.sequence() == phase_transfer_sequence(trace, WALK_PTS_CONFIG)


def test_incremental_overflow_leaves_every_channel_unchanged() -> None:
    """All channels are extended in one call: a chunk that overflows in one is not appended."""
    trace = _noisy_steps(3)
    pts = IncrementalPTS(None, 3)
    pts.extend(trace[:150])
    huge = trace[150:200].copy()
    huge[:, 1] = 1e120  # Eq. (11) overflows in channel 1 only
    with pytest.raises(ValueError, match="samples too large"):
        pts.extend(huge)
    assert pts.n_samples == 150
    assert pts.sequence() == phase_transfer_sequence(trace[:150])
    pts.extend(trace[150:])
    assert pts.sequence() == phase_transfer_sequence(trace)


def test_incremental_equals_offline_with_equal_peaks() -> None:
    """Piecewise-constant channels repeat windows exactly, so equal change scores (ties) occur."""
    trace = _steps(400, [[60, 75, 200, 215], [100, 112, 300], [150, 160, 170, 350]])
    config = PTSConfig.default(3, min_separation=40)  # wider than w + n: peaks of 1 compete
    pts = IncrementalPTS(config, 3)
    for chunk in np.array_split(trace, 7):
        pts.extend(chunk)
        assert pts.events() == phase_transfer_events(trace[: pts.n_samples], config)
    assert len(pts.sequence()) >= 6


# ------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    "trace,pattern",
    [
        (np.zeros(100), r"trace must be a float array of shape \(n_samples, n_channels\)"),
        (np.zeros((100, 2, 2)), r"got shape \(100, 2, 2\)"),
        (np.r_[np.zeros((60, 2)), [[0.0, np.nan]]], r"NaN or inf at sample 60, channel 1"),
        (np.zeros((100, 3)), r"trace has 3 channels but config has 11"),
        (np.zeros((30, 11)), r"trace has 30 samples but channel 10 \(label 'b', w=16, n=4\)"),
    ],
)
def test_bad_traces_raise(trace: np.ndarray, pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        phase_transfer_sequence(trace, SITUP_PTS_CONFIG)


def test_bad_configs_raise() -> None:
    with pytest.raises(ValueError, match="w must be an integer >= 2"):
        ChannelConfig(1, 4, "x")
    with pytest.raises(ValueError, match="n must be an integer >= 1"):
        ChannelConfig(8, 2.5, "x")
    with pytest.raises(ValueError, match="label must be a non-empty str"):
        ChannelConfig(8, 4, "")
    with pytest.raises(ValueError, match=r"channel labels must be unique; repeated: \['x'\]"):
        PTSConfig.from_rows([(8, 4, "x"), (6, 6, "x")])
    with pytest.raises(ValueError, match="at least one ChannelConfig"):
        PTSConfig(())
    with pytest.raises(ValueError, match=r"channels\[1\] must be a ChannelConfig"):
        PTSConfig((ChannelConfig(8, 4, "x"), (6, 6, "y")))
    with pytest.raises(ValueError, match="channels must be a sequence of ChannelConfig"):
        PTSConfig(ChannelConfig(8, 4, "x"))
    with pytest.raises(ValueError, match=r"threshold must be in \(0, 1\]"):
        PTSConfig.default(2, threshold=2.0)
    with pytest.raises(ValueError, match="min_separation must be an integer >= 1"):
        PTSConfig.default(2, min_separation=0)
    with pytest.raises(ValueError, match="centre must be a bool"):
        PTSConfig.default(2, centre="yes")
    with pytest.raises(ValueError, match="config must be a PTSConfig or None"):
        phase_transfer_sequence(np.zeros((50, 2)), {"w": 8})


def test_incremental_bad_arguments() -> None:
    with pytest.raises(ValueError, match="n_channels has 3 channels but config has 11"):
        IncrementalPTS(SITUP_PTS_CONFIG, 3)
    with pytest.raises(ValueError, match="n_channels must be an integer >= 1"):
        IncrementalPTS(None, 0)
    pts = IncrementalPTS(None, 2)
    with pytest.raises(ValueError, match=r"samples must have shape \(k, 2\)"):
        pts.extend(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"samples must be a float array of shape"):
        pts.extend(np.zeros(2))
    pts.extend(np.zeros((0, 2)))
    assert pts.n_samples == 0


def test_table_one_in_the_envs_equals_table_one_in_reward_shaping():
    """Table I (simulation column) is typed twice: in each env (``pts_config``, which owns the
    trace; the env modules do not import reward_shaping) and in ``reward_shaping.pts`` (with
    the sensor descriptions and the real-robot column). They must not drift apart."""
    from lfd_gym.envs.sit_up import SITUP_PTS_CONFIG as SITUP_ROWS
    from lfd_gym.envs.walk import WALK_PTS_CONFIG as WALK_ROWS

    for rows, table in ((SITUP_ROWS, SITUP_PTS_CONFIG), (WALK_ROWS, WALK_PTS_CONFIG)):
        assert [(c.w, c.n, c.label) for c in table.channels] == list(rows)
