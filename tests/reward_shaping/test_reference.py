"""Reference trace coercion and automatic reference selection."""

from __future__ import annotations

import sys
import types
from dataclasses import dataclass

import numpy as np
import pytest

from reward_shaping.reference import as_trace, select_reference


@dataclass
class FakeDemo:
    """Stands in for lfd_gym.demos.Demo: the two attributes select_reference reads."""

    sensor_trace: np.ndarray
    success: bool


def encoded(labels: str, n_channels: int = 2) -> np.ndarray:
    """A trace whose fake PTS is ``list(labels)``: channel 0 holds the label codes."""
    trace = np.zeros((max(len(labels), 1), n_channels))
    trace[:, 0] = -1.0
    trace[: len(labels), 0] = [ord(ch) for ch in labels]
    return trace


@dataclass(frozen=True)
class FakePTSConfig:
    rows: tuple

    @classmethod
    def from_rows(cls, rows):
        return cls(tuple(rows))


@pytest.fixture
def fake_pts(monkeypatch):
    """Replace reward_shaping.pts by a PTS that decodes the labels stored in channel 0."""
    module = types.ModuleType("reward_shaping.pts")
    calls = []

    def phase_transfer_sequence(trace, config=None):
        calls.append(config)
        return [chr(int(v)) for v in trace[:, 0] if v >= 0]

    module.phase_transfer_sequence = phase_transfer_sequence
    module.PTSConfig = FakePTSConfig
    monkeypatch.setitem(sys.modules, "reward_shaping.pts", module)
    return calls


def test_as_trace_accepts_demo_and_array():
    trace = np.arange(6.0).reshape(3, 2)
    assert as_trace(FakeDemo(trace, True)) is not None
    np.testing.assert_array_equal(as_trace(FakeDemo(trace, True)), trace)
    out = as_trace(trace.tolist())
    assert out.dtype == np.float64 and out.shape == (3, 2)


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.zeros(3), "shape"),
        (np.zeros((0, 2)), "n_samples >= 1"),
        (np.array([[0.0, np.nan]]), "NaN"),
        (np.array([[0.0, np.inf]]), "inf"),
        ("not a trace", "sensor_trace"),
    ],
)
def test_as_trace_rejects(bad, match):
    with pytest.raises(ValueError, match=match):
        as_trace(bad)


def test_medoid_picks_the_consensus(fake_pts):
    demos = [
        FakeDemo(encoded("0123"), True),
        FakeDemo(encoded("01x23"), True),  # the consensus plus one extra label
        FakeDemo(encoded("0123"), True),
        FakeDemo(encoded("9999"), False),  # unsuccessful: ignored
        FakeDemo(encoded("013"), True),
    ]
    # Symmetric ratios to the others: demo 0 -> (1 + (4/4 + 4/5)/2 + (3/4 + 1)/2) / 3 = 0.925,
    # demo 1 -> ((4/5 + 1)/2 * 2 + (3/5 + 1)/2) / 3 = 0.8667, demo 4 -> 0.85; demo 2 ties with
    # demo 0 and loses the tie.
    assert select_reference(demos) == 0
    assert fake_pts == [None] * 4  # one PTS per successful demo, with the default config


def test_medoid_is_not_fooled_by_a_short_sequence(fake_pts):
    # Alone, the ratio |LCS| / |O_candidate| would score "1" a perfect 1 against everything.
    demos = [
        (encoded("1"), True),
        (encoded("0123"), True),
        (encoded("01234"), True),
        (encoded("0123"), True),
    ]
    assert select_reference(demos) == 1


def test_config_is_passed_to_the_pts(fake_pts):
    demos = [(encoded("01"), True), (encoded("01"), True)]
    config = FakePTSConfig(((8, 8, "0"), (6, 6, "1")))
    assert select_reference(demos, config=config) == 0
    assert fake_pts == [config, config]
    # Table I rows, the form an env's pts_config may take, become a PTSConfig.
    fake_pts.clear()
    select_reference(demos, config=[(8, 8, "0"), [6, 6, "1"]])
    assert fake_pts == [config, config]
    with pytest.raises(ValueError, match="config must be"):
        select_reference(demos, config=3)


def test_single_successful_demo_and_explicit_index(fake_pts):
    demos = [(encoded("0"), False), (encoded("01"), True), (encoded("1"), False)]
    assert select_reference(demos) == 1
    assert fake_pts == []  # nothing to compare: no PTS computed
    assert select_reference(demos, index=2) == 2
    assert select_reference(demos, index=-1) == 2


def test_errors(fake_pts):
    with pytest.raises(ValueError, match="empty"):
        select_reference([])
    with pytest.raises(ValueError, match="none of the 2"):
        select_reference([(encoded("0"), False), (encoded("1"), False)])
    with pytest.raises(ValueError, match="index must be"):
        select_reference([(encoded("0"), True)], index=1)
    with pytest.raises(ValueError, match="method must be"):
        select_reference([(encoded("0"), True)], method="best")
    with pytest.raises(TypeError, match=r"demos\[0\]"):
        select_reference([np.zeros((2, 2))])
    with pytest.raises(ValueError, match=r"demos\[1\] contains NaN"):
        select_reference([(encoded("0"), True), FakeDemo(np.full((2, 2), np.nan), True)])


def test_with_the_real_pts():
    pts = pytest.importorskip("reward_shaping.pts")
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 300)[:, None]
    base = np.hstack([np.sin(6 * t), np.cos(4 * t), np.tanh(8 * (t - 0.5))])
    demos = [(base + 0.01 * rng.normal(size=base.shape), True) for _ in range(3)]
    chosen = select_reference(demos)
    assert chosen in (0, 1, 2)
    assert isinstance(pts.phase_transfer_sequence(demos[chosen][0]), list)
