"""The sample clock every lfd-gym env shares: physics steps per sensor sample, samples per step.

Each env steps MuJoCo ``substeps`` times per sensor sample (``sensor_dt``) and records
``samples_per_step`` samples per env step (``control_dt``); both must divide exactly. Every
``info["sensor_trace"]`` has ``max_trace_samples`` rows (:func:`pad_trace`), the first
``info["sensor_trace_len"]`` of them recorded and the rest :data:`TRACE_PAD`.
"""

from __future__ import annotations

import numpy as np

#: The value of every row of ``info["sensor_trace"]`` past ``info["sensor_trace_len"]``: 0.0, not
#: NaN, so that two equal infos compare equal under ``==`` and Gymnasium's ``data_equivalence``
#: (``NaN != NaN``). Only ``sensor_trace_len`` says which rows are samples; never read the padding.
TRACE_PAD: float = 0.0


def sample_clock(timestep: float, sensor_dt: float, control_dt: float) -> tuple[int, int]:
    """``(substeps, samples_per_step)`` for a model ``timestep`` (s).

    Raises ``ValueError`` naming the argument unless ``sensor_dt`` is a multiple of the MJCF
    timestep and ``control_dt`` a positive multiple of ``sensor_dt``.
    """
    substeps = round(sensor_dt / timestep)
    if substeps < 1 or not np.isclose(substeps * timestep, sensor_dt):
        raise ValueError(
            f"sensor_dt={sensor_dt} must be a multiple of the MJCF timestep {timestep}"
        )
    samples = round(control_dt / sensor_dt)
    if samples < 1 or not np.isclose(samples * sensor_dt, control_dt):
        raise ValueError(
            f"control_dt={control_dt} must be a positive multiple of sensor_dt={sensor_dt}"
        )
    return substeps, samples


def pad_trace(trace: np.ndarray, rows: int) -> np.ndarray:
    """``trace`` (``k <= rows`` samples) padded with :data:`TRACE_PAD` to ``rows`` rows.

    ``trace`` itself if it is full. The sensor-trace contract: every reset and step reports
    ``rows`` (``max_trace_samples``) rows, so that vector envs stack the traces of their
    sub-envs, and ``info["sensor_trace_len"] = k``.

    Parameters
    ----------
    trace : array, shape (k, n_channels)
        The samples recorded, ``k <= rows``.
    rows : int
        Rows of the padded trace (``max_trace_samples``).

    Returns
    -------
    padded : array, shape (rows, n_channels)
        ``trace`` in the first ``k`` rows, :data:`TRACE_PAD` after them.

    Raises
    ------
    ValueError
        If ``k > rows``.

    >>> pad_trace(np.ones((1, 2)), 3)
    array([[1., 1.],
           [0., 0.],
           [0., 0.]])
    """
    k = trace.shape[0]
    if k == rows:
        return trace
    if k > rows:
        raise ValueError(f"a sensor trace of {k} samples does not fit max_trace_samples={rows}")
    out = np.empty((rows, trace.shape[1]))
    out[:k] = trace
    out[k:] = TRACE_PAD
    return out
