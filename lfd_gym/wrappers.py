"""Wrappers for using lfd-gym tasks in Gymnasium vector environments.

``info["sensor_trace"]`` (the sensor-trace contract) has as many rows as the step recorded: 1
after ``reset``, the lead-in plus a step on the sit-up's first step, fewer when a physics blow-up
cut the step short. Gymnasium's ``SyncVectorEnv`` and ``AsyncVectorEnv`` stack every array-valued
info key into one array shaped by the first environment's value (they assume "all instances of
the np.array info are of the same shape"), so traces of different lengths in one vector step
either raise or, worse, are broadcast: a one-row reset trace is silently copied over all 80 rows
of a walk step's slot. ``PadSensorTrace`` makes every trace ``max_trace_samples`` rows long
(NaN padding) and records the true length, so that vector environments stack traces safely;
``unpad_traces`` gives the per-environment traces back.

Hand-written because it is the sensor-trace contract of this project; everything else is
Gymnasium's. Apply shaping wrappers (``reward_shaping``) inside it: they need the true trace.

Example
-------
>>> import gymnasium as gym
>>> import lfd_gym
>>> from lfd_gym.wrappers import PadSensorTrace, unpad_traces
>>> envs = gym.make_vec("lfd_gym/Walk-v0", 4, wrappers=[PadSensorTrace])
>>> _, info = envs.reset(seed=0)
>>> [t.shape for t in unpad_traces(info)]
[(1, 7), (1, 7), (1, 7), (1, 7)]
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["PadSensorTrace", "unpad_traces"]


class PadSensorTrace(gym.Wrapper):
    """Pad ``info["sensor_trace"]`` to a fixed number of rows; add ``info["sensor_trace_len"]``.

    Parameters
    ----------
    env : gymnasium.Env
        An lfd-gym task (or a wrapper of one): its unwrapped env has ``sensor_names`` and
        ``max_trace_samples``.
    max_samples : int, optional
        Rows of every padded trace; default ``env.unwrapped.max_trace_samples``. A step that
        records more rows raises ``ValueError`` (nothing is cut off).

    Notes
    -----
    Rows past ``info["sensor_trace_len"]`` are NaN. The observation, reward and every other
    info key pass through unchanged.
    """

    def __init__(self, env: gym.Env, max_samples: int | None = None) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not hasattr(base, "sensor_names"):
            raise TypeError(
                f"env must be an lfd-gym task with sensor_names, got {type(base).__name__}"
            )
        if max_samples is None:
            max_samples = getattr(base, "max_trace_samples", None)
        if isinstance(max_samples, bool) or not isinstance(max_samples, int | np.integer):
            raise TypeError(f"max_samples must be a positive int, got {max_samples!r}")
        if max_samples < 1:
            raise ValueError(f"max_samples must be a positive int, got {max_samples}")
        self.max_samples = int(max_samples)
        self._n_channels = len(base.sensor_names)

    def _pad(self, info: dict[str, Any]) -> dict[str, Any]:
        trace = np.asarray(info["sensor_trace"], dtype=np.float64)
        k = trace.shape[0]
        if k > self.max_samples:
            raise ValueError(
                f"sensor_trace has {k} rows, more than max_samples={self.max_samples}; "
                "pass a larger max_samples to PadSensorTrace"
            )
        padded = np.full((self.max_samples, self._n_channels), np.nan)
        padded[:k] = trace
        return {**info, "sensor_trace": padded, "sensor_trace_len": k}

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return obs, self._pad(info)

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._pad(info)


def unpad_traces(info: dict[str, Any]) -> list[np.ndarray]:
    """Per-environment sensor traces of a vector env's (or one ``PadSensorTrace``'s) info.

    Parameters
    ----------
    info : dict
        The info of a vector step or reset whose environments are wrapped in
        ``PadSensorTrace`` (``sensor_trace`` shape ``(n_envs, max_samples, C)``), or of one
        wrapped environment (shape ``(max_samples, C)``).

    Returns
    -------
    traces : list of arrays
        ``trace[:sensor_trace_len]`` for each environment (one element for a single env).
    """
    if "sensor_trace_len" not in info:
        raise KeyError("info has no 'sensor_trace_len': wrap each env in PadSensorTrace")
    traces = np.asarray(info["sensor_trace"])
    lengths = np.atleast_1d(np.asarray(info["sensor_trace_len"]))
    if traces.ndim == 2:
        traces = traces[None]
    return [traces[i, : int(n)] for i, n in enumerate(lengths)]
