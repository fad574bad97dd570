"""RSST speed and change-point accuracy, measured side by side in one run.

Run from the repository root::

    python benchmarks/shaping_rsst.py

``benchmarks/shaping.py`` imports :func:`bench_rsst` and prints the figures it returns:

1. speed: ``reward_shaping.rsst.rsst_scores`` (numba kernel, compiled and warmed up first) over
   ``rsst_scores_reference`` (the same definition as a plain per-window ``np.linalg.svd`` Python
   loop) on a 300-sample sit-up-like trace and a 2000-sample one, ``w = n = 10``; time ratio
   reference / fast (target >= 10) and the largest absolute difference of the scores. Times are
   the minimum over interleaved repeats, so background load inflates both sides alike;
2. the incremental cost: ``IncrementalPTS.extend`` + ``sequence`` per 120-sample step on an
   11-channel trace with ``SITUP_PTS_CONFIG`` (the shape of ``lfd_gym/SitUp-v0``'s steps);
3. change-point accuracy (:func:`rsst_accuracy`): precision and recall of ``change_points`` of
   ``rsst_scores`` against the true change points of seeded synthetic signals (step, ramp,
   frequency change, and the harder slow-frequency case) at noise std 0, 0.05, 0.1 and 0.2 (the
   changes are of order 1), a detection counting when within ``+-w`` samples of a true change
   point (one-to-one matching).

The synthetic signals (also used by ``tests/reward_shaping/test_rsst.py``) are defined here, so
the figures the tests assert and the figures this script reports come from one definition.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

try:
    import reward_shaping.rsst  # noqa: F401
except ImportError:  # run as a script from a checkout that is not pip-installed
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lfd_gym.progress import progress
from reward_shaping.rsst import change_points, rsst_scores, rsst_scores_reference

__all__ = [
    "SIGNAL_KINDS",
    "bench_rsst",
    "frequency_signal",
    "main",
    "match_change_points",
    "ramp_signal",
    "rsst_accuracy",
    "sit_up_like_trace",
    "slow_frequency_signal",
    "step_signal",
]

_W = 10  # RSST window length n_r of the synthetic study and the speed runs
_N = 10  # RSST number of windows n_c
_N_SAMPLES = 400  # per synthetic signal
_N_CHANGES = 4  # change points per synthetic signal
_NOISE = 0.1  # std of the additive Gaussian noise (changes are of order 1)
_NOISE_LEVELS = (0.0, 0.05, 0.1, 0.2)  # reported by bench_rsst


# --------------------------------------------------------------------------------------------
# Synthetic signals with known change points
# --------------------------------------------------------------------------------------------


def _change_locations(
    rng: np.random.Generator, n_samples: int, n_changes: int, w: int
) -> np.ndarray:
    """Sorted change points, >= 4 w apart and >= 3 w from both ends."""
    while True:
        locs = np.sort(rng.integers(3 * w, n_samples - 3 * w, n_changes))
        if np.all(np.diff(locs) >= 4 * w):
            return locs


def step_signal(
    rng: np.random.Generator,
    *,
    n_samples: int = _N_SAMPLES,
    n_changes: int = _N_CHANGES,
    noise: float = _NOISE,
    w: int = _W,
) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-constant signal: jumps of random sign and size U(1, 3) at the change points.

    Returns
    -------
    x : array, shape (n_samples,)
    changes : array of int, shape (n_changes,)
        The first sample of each new level.
    """
    changes = _change_locations(rng, n_samples, n_changes, w)
    bounds = np.r_[0, changes, n_samples]
    x = np.empty(n_samples)
    level = rng.uniform(-1.0, 1.0)
    for i in range(n_changes + 1):
        x[bounds[i] : bounds[i + 1]] = level
        level += rng.choice([-1.0, 1.0]) * rng.uniform(1.0, 3.0)
    return x + noise * rng.standard_normal(n_samples), changes


def ramp_signal(
    rng: np.random.Generator,
    *,
    n_samples: int = _N_SAMPLES,
    n_changes: int = _N_CHANGES,
    noise: float = _NOISE,
    w: int = _W,
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous piecewise-linear signal alternating flat and ramp segments (slope changes).

    The first segment is flat; ramps have slope of random sign and size U(0.05, 0.15) per
    sample. Each change point is a kink (slope 0 -> ramp or ramp -> 0).
    """
    changes = _change_locations(rng, n_samples, n_changes, w)
    bounds = np.r_[0, changes, n_samples]
    slope = np.zeros(n_samples)
    for i in range(1, n_changes + 1, 2):
        slope[bounds[i] : bounds[i + 1]] = rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.15)
    x = np.concatenate(([0.0], np.cumsum(slope[:-1])))
    return x + noise * rng.standard_normal(n_samples), changes


def _frequency_switch(
    rng: np.random.Generator,
    periods: tuple[float, float],
    n_samples: int,
    n_changes: int,
    noise: float,
    w: int,
) -> tuple[np.ndarray, np.ndarray]:
    changes = _change_locations(rng, n_samples, n_changes, w)
    bounds = np.r_[0, changes, n_samples]
    omega = np.empty(n_samples)
    for i in range(n_changes + 1):
        omega[bounds[i] : bounds[i + 1]] = 2.0 * np.pi / periods[i % 2]
    phase = rng.uniform(0.0, 2.0 * np.pi) + np.concatenate(([0.0], np.cumsum(omega[:-1])))
    return np.sin(phase) + noise * rng.standard_normal(n_samples), changes


def frequency_signal(
    rng: np.random.Generator,
    *,
    n_samples: int = _N_SAMPLES,
    n_changes: int = _N_CHANGES,
    noise: float = _NOISE,
    w: int = _W,
) -> tuple[np.ndarray, np.ndarray]:
    """Unit sinusoid (continuous phase) whose period alternates between 2 w and 0.6 w samples."""
    return _frequency_switch(rng, (2.0 * w, 0.6 * w), n_samples, n_changes, noise, w)


def slow_frequency_signal(
    rng: np.random.Generator,
    *,
    n_samples: int = _N_SAMPLES,
    n_changes: int = _N_CHANGES,
    noise: float = _NOISE,
    w: int = _W,
) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`frequency_signal` with periods 4 w and 0.8 w: a known weak case.

    A window of a quarter of the slow period looks like a ramp or a bend by turns, so the
    Eq. (11) filter and the subspaces change every half period and RSST finds extra peaks
    there (low precision); choose ``w`` near the slowest period for such signals.
    """
    return _frequency_switch(rng, (4.0 * w, 0.8 * w), n_samples, n_changes, noise, w)


SignalMaker = Callable[..., tuple[np.ndarray, np.ndarray]]

#: The synthetic signal kinds of the accuracy study, by name.
SIGNAL_KINDS: dict[str, SignalMaker] = {
    "step": step_signal,
    "ramp": ramp_signal,
    "frequency": frequency_signal,
    "slow frequency": slow_frequency_signal,
}


def match_change_points(
    detected: np.ndarray, true: np.ndarray, tolerance: int
) -> tuple[int, int, int]:
    """One-to-one matching of detections to true change points within ``+-tolerance``.

    Each true change point (in time order) takes the nearest unmatched detection within the
    tolerance.

    Returns
    -------
    (matched, n_detected, n_true) : tuple of int
        Precision is ``matched / n_detected``, recall ``matched / n_true``.
    """
    free = list(np.asarray(detected, dtype=int))
    matched = 0
    for t in np.asarray(true, dtype=int):
        near = [d for d in free if abs(d - t) <= tolerance]
        if near:
            free.remove(min(near, key=lambda d: (abs(d - t), d)))
            matched += 1
    return matched, len(detected), len(true)


def rsst_accuracy(
    n_signals: int = 50,
    *,
    seed: int = 0,
    noise: float = _NOISE,
    w: int = _W,
    n: int = _N,
    kinds: tuple[str, ...] = tuple(SIGNAL_KINDS),
) -> dict[str, tuple[float, float]]:
    """Pooled precision and recall of RSST change points on seeded synthetic signals.

    Signal ``i`` of each kind uses ``np.random.default_rng([seed, i])``; change points are
    ``change_points(rsst_scores(x, w, n), min_separation=w + n)`` (default threshold and noise
    floor, as the phase transfer sequence uses them).

    Returns
    -------
    dict
        ``{kind: (precision, recall)}``, pooled over the ``n_signals`` signals.
    """
    figures = {}
    for kind in kinds:
        make = SIGNAL_KINDS[kind]
        matched = detected = true = 0
        for i in range(n_signals):
            x, changes = make(np.random.default_rng([seed, i]), noise=noise, w=w)
            peaks = change_points(rsst_scores(x, w, n), min_separation=w + n)
            m, d, t = match_change_points(peaks, changes, w)
            matched, detected, true = matched + m, detected + d, true + t
        figures[kind] = (matched / max(detected, 1), matched / max(true, 1))
    return figures


# --------------------------------------------------------------------------------------------
# Speed
# --------------------------------------------------------------------------------------------


def sit_up_like_trace(n_samples: int, rng: np.random.Generator) -> np.ndarray:
    """A joint-angle-like signal: rest, a smooth lift (0 -> 88 deg), a hold, a settle; noise.

    Shape of the hip pitch encoder in the sit-up (Table III action 1 drives it to 88 deg).
    """
    t = np.linspace(0.0, 1.0, n_samples)
    lift = 88.0 / (1.0 + np.exp(-(t - 0.35) / 0.04))
    settle = -6.0 / (1.0 + np.exp(-(t - 0.75) / 0.02))
    return lift + settle + 0.2 * rng.standard_normal(n_samples)


def _min_time(fn: Callable[[], object], repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def _speed_figures(x: np.ndarray, w: int, n: int, repeat: int) -> tuple[float, float, float]:
    fast = rsst_scores(x, w, n)  # also compiles / loads the numba kernel
    ref = rsst_scores_reference(x, w, n)
    t_fast = t_ref = np.inf
    for _ in range(repeat):  # interleaved, so drift hits both sides alike
        t_fast = min(t_fast, _min_time(lambda: rsst_scores(x, w, n), 3))
        t_ref = min(t_ref, _min_time(lambda: rsst_scores_reference(x, w, n), 1))
    return t_fast, t_ref, float(np.max(np.abs(fast - ref)))


def _incremental_step_time(repeat: int) -> tuple[float, int]:
    from reward_shaping.pts import SITUP_PTS_CONFIG, IncrementalPTS

    rng = np.random.default_rng(1)
    n_channels = SITUP_PTS_CONFIG.n_channels
    trace = np.column_stack([sit_up_like_trace(241, rng) for _ in range(n_channels)])
    chunks = [trace[:1], trace[1:121], trace[121:241]]
    pts = IncrementalPTS(SITUP_PTS_CONFIG, n_channels)

    def episode() -> int:
        pts.reset()
        for chunk in chunks:
            pts.extend(chunk)
            pts.sequence()
        return len(pts.sequence())

    length = episode()  # warm-up
    return _min_time(episode, repeat) / 2, length  # two 120-sample steps per episode


def bench_rsst(*, repeat: int = 5, n_signals: int = 50, quiet: bool = False) -> dict[str, str]:
    """All figures of this benchmark, as ``{name: printed value}``.

    Parameters
    ----------
    repeat : int, default 5
        Interleaved timing rounds (the minimum is kept).
    n_signals : int, default 50
        Synthetic signals per kind for the accuracy figures.
    quiet : bool
        No progress bar.
    """
    figures: dict[str, str] = {}
    rng = np.random.default_rng(0)
    for n_samples in (300, 2000):
        x = sit_up_like_trace(n_samples, rng)
        t_fast, t_ref, diff = _speed_figures(x, _W, _N, repeat)
        figures[f"rsst_scores, {n_samples} samples, w=n={_W}"] = (
            f"fast {t_fast * 1e3:.2f} ms, per-window np.linalg.svd loop {t_ref * 1e3:.1f} ms, "
            f"speed ratio {t_ref / t_fast:.1f}x (target >= 10), max |diff| {diff:.1e}"
        )
    try:
        step, length = _incremental_step_time(repeat)
        figures["IncrementalPTS extend+sequence, SITUP_PTS_CONFIG, 120-sample step"] = (
            f"{step * 1e3:.2f} ms per step (11 channels; final PTS length {length})"
        )
    except ImportError as err:  # reward_shaping package not importable as a whole
        figures["IncrementalPTS extend+sequence"] = f"skipped ({err})"
    for noise in progress(_NOISE_LEVELS, desc="change-point accuracy", quiet=quiet, leave=False):
        accuracy = rsst_accuracy(n_signals, noise=noise)
        line = ", ".join(f"{kind} P {p:.3f} R {r:.3f}" for kind, (p, r) in accuracy.items())
        figures[f"change points, noise std {noise:g} ({n_signals} signals/kind, +-w)"] = line
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    print(
        f"RSST benchmark (w = n = {_W}; synthetic signals: {_N_SAMPLES} samples, "
        f"{_N_CHANGES} change points each, P = precision, R = recall)"
    )
    for key, value in bench_rsst(quiet=args.quiet).items():
        print(f"  {key}: {value}")


if __name__ == "__main__":
    main()
