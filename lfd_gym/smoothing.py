"""Smoothing and resampling of recorded demonstrations (the apple paper's LfD pre-processing).

*Integrating simulation with robotic learning from demonstration*, "LfD phase": "The recorded
movement was very noisy thus it was smoothed with a 7th degree polynomial and resampled at
constant intervals such that each trajectory was represented by N = 24 points."

It lives beside the demonstrations (``lfd_gym.human_demos`` records and processes them) so that
the environment package needs nothing of the learners; ``baselines.dmp`` re-exports
:func:`resample_demo` for the DMP pipeline. Pure numpy (``numpy.polynomial``); written by hand
only as the thin check-and-call around it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["resample_demo"]


def _positive_int(name: str, value: int) -> int:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def _trajectory(name: str, Y: np.ndarray) -> np.ndarray:
    """Check ``Y : array, shape (n_samples, n_dims)``: finite, at least 2 samples."""
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 1:
        Y = Y[:, None]
    if Y.ndim != 2:
        raise ValueError(f"{name} must have shape (n_samples, n_dims), got shape {Y.shape}")
    if Y.shape[0] < 2:
        raise ValueError(
            f"{name} must have at least 2 samples, shape (n_samples >= 2, n_dims), "
            f"got shape {Y.shape}"
        )
    if Y.shape[1] < 1:
        raise ValueError(f"{name} must have at least one dimension, got shape {Y.shape}")
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"{name} must be finite (no NaN or inf), shape (n_samples, n_dims)")
    return Y


def resample_demo(t: np.ndarray, Y: np.ndarray, n_steps: int = 24, degree: int = 7) -> np.ndarray:
    """Smooth a noisy demonstration with a polynomial and resample it at equal intervals.

    The apple paper's LfD pre-processing: "smoothed with a 7th degree polynomial and resampled
    at constant intervals such that each trajectory was represented by N = 24 points". Each
    axis is fitted on its own (least squares, ``numpy.polynomial.Polynomial.fit``).

    Parameters
    ----------
    t : array, shape (n_samples,)
        Sample times, increasing.
    Y : array, shape (n_samples, n_dims)
        Recorded positions.
    n_steps : int
        Number of output samples N.
    degree : int
        Polynomial degree (needs n_samples > degree).

    Returns
    -------
    Y_resampled : array, shape (n_steps, n_dims)
        The fitted polynomial at n_steps equal intervals from t[0] to t[-1].
    """
    Y = _trajectory("Y", Y)
    t = np.asarray(t, dtype=float)
    if t.shape != (Y.shape[0],) or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError(
            f"t must be finite, strictly increasing, shape (n_samples,) = ({Y.shape[0]},)"
        )
    degree = _positive_int("degree", degree)
    if Y.shape[0] <= degree:
        raise ValueError(f"Y needs more than degree={degree} samples, got {Y.shape[0]}")
    n_steps = _positive_int("n_steps", n_steps)
    t_new = np.linspace(t[0], t[-1], n_steps)
    out = np.empty((n_steps, Y.shape[1]))
    for d in range(Y.shape[1]):
        out[:, d] = np.polynomial.Polynomial.fit(t, Y[:, d], degree)(t_new)
    return out
