"""Phase transfer sequence (PTS): the time-ordered labels of every sensor's change points.

Section II-III of the phase transfer sequence paper: for each sensor ``p`` of the set
``P = {p_1, ..., p_Np}`` the RSST change score ``x_s^p(t)`` (Algorithm 1,
:mod:`reward_shaping.rsst`) is computed with that sensor's windows ``(w, n)``, its local maxima
are the changing times ``t^p``, each is labelled with the sensor's symbol, and the phase
transfer sequence ``O`` is the labels sorted by time (Fig. 1 (B) i-iv). Table I gives the
windows and labels for the sit-up and the walk; they are :data:`SITUP_PTS_CONFIG` and
:data:`WALK_PTS_CONFIG` (simulation column) and the ``*_REAL`` variants (real-robot column).

Choices made here (the paper does not specify them):

* changing times are ``rsst.change_points(x_s, threshold=0.5, min_separation=w + n)``: peaks of
  at least half the step-7 local maximum, at least ``w + n`` samples apart (the width of the
  step-7 neighbourhood), see :class:`PTSConfig`;
* ties: events at the same sample are ordered by channel (column) index;
* a channel whose trace is shorter than ``min_length(w, n) = w + n + max(n, w - 1)`` has no
  change score: :func:`phase_transfer_sequence` raises ``ValueError`` (a whole trace that short
  is a mistake), while :class:`IncrementalPTS` simply has no events for it yet;
* labels must be unique (a label names a sensor) and non-empty; they may be longer than one
  character (the default labels of a 12-channel trace run to ``"11"``).

Everything here is the project's own (small) logic on top of :mod:`reward_shaping.rsst`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from reward_shaping.rsst import (
    DEFAULT_NOISE_FLOOR,
    DEFAULT_THRESHOLD,
    _check_fraction,
    _check_int,
    _RSSTBank,
    change_points,
    rsst_scores,
)

__all__ = [
    "SITUP_PTS_CONFIG",
    "SITUP_PTS_CONFIG_REAL",
    "WALK_PTS_CONFIG",
    "WALK_PTS_CONFIG_REAL",
    "ChannelConfig",
    "IncrementalPTS",
    "PTSConfig",
    "phase_transfer_events",
    "phase_transfer_sequence",
]

_DEFAULT_WINDOW = 10  # w = n = 10 per channel when no config is given


@dataclass(frozen=True)
class ChannelConfig:
    """RSST windows and PTS label of one sensor channel (one row of Table I).

    Parameters
    ----------
    w : int
        RSST window length ``n_r`` (Hankel rows), >= 2.
    n : int
        RSST number of windows ``n_c`` (Hankel columns), >= 1.
    label : str
        Symbol of this sensor in the phase transfer sequence (non-empty).
    name : str, default ""
        Optional description (Table I's part and sensor name); not used in computations.
    """

    w: int
    n: int
    label: str
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "w", _check_int("w", self.w, 2, "RSST window length n_r, the Hankel rows")
        )
        object.__setattr__(
            self, "n", _check_int("n", self.n, 1, "RSST number of windows n_c, the Hankel columns")
        )
        if not isinstance(self.label, str) or not self.label:
            raise ValueError(f"label must be a non-empty str, got {self.label!r}")
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a str, got {self.name!r}")

    @property
    def min_length(self) -> int:
        """Fewest samples for one change score: ``w + n + max(n, w - 1)``."""
        return self.w + self.n + max(self.n, self.w - 1)


@dataclass(frozen=True)
class PTSConfig:
    """Per-channel RSST windows and labels, plus the change-point parameters of the PTS.

    The channels are in the order of the trace's columns.

    Parameters
    ----------
    channels : tuple of ChannelConfig
        One per trace column (a list is converted); at least one; labels unique.
    threshold : float in (0, 1], default 0.5
        Minimum normalised change score of a changing time (``rsst.change_points``).
    min_separation : int >= 1 or None, default None
        Minimum samples between two changing times of one channel; ``None`` means ``w + n`` of
        that channel (the step-7 neighbourhood).
    noise_floor : float in [0, 1], default 0.05
        Step-7 noise floor of ``rsst.rsst_scores`` (0: the paper's literal normalisation).
    centre : bool, default True
        Centre the Hankel columns (offset invariance); ``False``: the literal Algorithm 1.

    Examples
    --------
    >>> cfg = PTSConfig.default(3)
    >>> cfg.labels, cfg.min_length
    (('0', '1', '2'), 30)
    >>> PTSConfig.from_rows([(8, 8, "x"), (16, 4, "y")]).channels[1]
    ChannelConfig(w=16, n=4, label='y', name='')
    """

    channels: tuple[ChannelConfig, ...]
    threshold: float = DEFAULT_THRESHOLD
    min_separation: int | None = None
    noise_floor: float = DEFAULT_NOISE_FLOOR
    centre: bool = True

    def __post_init__(self) -> None:
        channels = self.channels
        if isinstance(channels, ChannelConfig) or not isinstance(channels, Iterable):
            raise ValueError(
                "channels must be a sequence of ChannelConfig (one per trace column), "
                f"got {channels!r}"
            )
        channels = tuple(channels)
        if not channels:
            raise ValueError("channels must hold at least one ChannelConfig, got none")
        for i, ch in enumerate(channels):
            if not isinstance(ch, ChannelConfig):
                raise ValueError(f"channels[{i}] must be a ChannelConfig(w, n, label), got {ch!r}")
        labels = tuple(ch.label for ch in channels)
        if len(set(labels)) != len(labels):
            dupes = sorted({lab for lab in labels if labels.count(lab) > 1})
            raise ValueError(f"channel labels must be unique; repeated: {dupes}")
        object.__setattr__(self, "channels", channels)
        object.__setattr__(
            self, "threshold", _check_fraction("threshold", self.threshold, allow_zero=False)
        )
        if self.min_separation is not None:
            object.__setattr__(
                self,
                "min_separation",
                _check_int("min_separation", self.min_separation, 1, "samples between peaks"),
            )
        object.__setattr__(
            self,
            "noise_floor",
            _check_fraction("noise_floor", self.noise_floor, allow_zero=True),
        )
        if not isinstance(self.centre, (bool, np.bool_)):
            raise ValueError(f"centre must be a bool, got {self.centre!r}")
        object.__setattr__(self, "centre", bool(self.centre))

    @classmethod
    def default(
        cls,
        n_channels: int,
        *,
        w: int = _DEFAULT_WINDOW,
        n: int = _DEFAULT_WINDOW,
        threshold: float = DEFAULT_THRESHOLD,
        min_separation: int | None = None,
        noise_floor: float = DEFAULT_NOISE_FLOOR,
        centre: bool = True,
    ) -> PTSConfig:
        """``n_channels`` channels with the same windows and labels ``"0", "1", ...``.

        Parameters
        ----------
        n_channels : int >= 1
        w, n : int, default 10
            RSST windows of every channel.
        threshold, min_separation, noise_floor, centre
            As in :class:`PTSConfig`.
        """
        n_channels = _check_int("n_channels", n_channels, 1, "number of trace columns")
        return cls(
            tuple(ChannelConfig(w, n, str(i)) for i in range(n_channels)),
            threshold=threshold,
            min_separation=min_separation,
            noise_floor=noise_floor,
            centre=centre,
        )

    @classmethod
    def from_rows(
        cls,
        rows: Iterable[Sequence],
        *,
        threshold: float = DEFAULT_THRESHOLD,
        min_separation: int | None = None,
        noise_floor: float = DEFAULT_NOISE_FLOOR,
        centre: bool = True,
    ) -> PTSConfig:
        """Build from ``(w, n, label)`` or ``(w, n, label, name)`` rows, e.g. Table I's.

        Parameters
        ----------
        rows : iterable of sequences
            One row per trace column.
        threshold, min_separation, noise_floor, centre
            As in :class:`PTSConfig`.
        """
        return cls(
            tuple(ChannelConfig(*row) for row in rows),
            threshold=threshold,
            min_separation=min_separation,
            noise_floor=noise_floor,
            centre=centre,
        )

    @property
    def n_channels(self) -> int:
        """Number of channels (trace columns)."""
        return len(self.channels)

    @property
    def labels(self) -> tuple[str, ...]:
        """The channel labels, in column order."""
        return tuple(ch.label for ch in self.channels)

    @property
    def names(self) -> tuple[str, ...]:
        """The channel descriptions, in column order."""
        return tuple(ch.name for ch in self.channels)

    @property
    def min_length(self) -> int:
        """Fewest samples for every channel to have a change score."""
        return max(ch.min_length for ch in self.channels)

    def separation(self, channel: int) -> int:
        """Minimum samples between two changing times of ``channel`` (column index)."""
        if self.min_separation is not None:
            return self.min_separation
        ch = self.channels[channel]
        return ch.w + ch.n


def _table(rows: list[tuple[int, int, str, str]]) -> PTSConfig:
    return PTSConfig(tuple(ChannelConfig(w, n, label, name) for w, n, label, name in rows))


#: Table I, sit-up, simulation column: the 11 sensors of ``lfd_gym/SitUp-v0``'s trace, in order
#: (labels 0-8, a, b: Table I has no label 9).
SITUP_PTS_CONFIG = _table(
    [
        (8, 8, "0", "left arm force x"),
        (6, 6, "1", "right arm force x"),
        (8, 8, "2", "left leg force x"),
        (8, 6, "3", "right leg force x"),
        (10, 10, "4", "left leg hip pitch encoder"),
        (10, 10, "5", "right leg hip pitch encoder"),
        (10, 10, "6", "left arm shoulder pitch encoder"),
        (10, 10, "7", "right arm shoulder pitch encoder"),
        (10, 10, "8", "torso pitch encoder"),
        (8, 4, "a", "head inertial pitch"),
        (16, 4, "b", "head inertial gyro y"),
    ]
)

#: Table I, sit-up, real-robot column (differs from simulation in n of channels 3, 4 and 6).
SITUP_PTS_CONFIG_REAL = _table(
    [
        (8, 8, "0", "left arm force x"),
        (6, 6, "1", "right arm force x"),
        (8, 8, "2", "left leg force x"),
        (8, 8, "3", "right leg force x"),
        (10, 4, "4", "left leg hip pitch encoder"),
        (10, 10, "5", "right leg hip pitch encoder"),
        (10, 4, "6", "left arm shoulder pitch encoder"),
        (10, 10, "7", "right arm shoulder pitch encoder"),
        (10, 10, "8", "torso pitch encoder"),
        (8, 4, "a", "head inertial pitch"),
        (16, 4, "b", "head inertial gyro y"),
    ]
)

#: Table I, walk, simulation column: 7 sensors, labels 0-6.
WALK_PTS_CONFIG = _table(
    [
        (8, 6, "0", "torso roll encoder"),
        (8, 6, "1", "right leg hip pitch encoder"),
        (8, 6, "2", "left leg hip pitch encoder"),
        (8, 6, "3", "right leg hip roll encoder"),
        (8, 6, "4", "left leg hip roll encoder"),
        (8, 8, "5", "left leg force z"),
        (8, 8, "6", "right leg force z"),
    ]
)

#: Table I, walk, real-robot column.
WALK_PTS_CONFIG_REAL = _table(
    [
        (10, 10, "0", "torso roll encoder"),
        (20, 10, "1", "right leg hip pitch encoder"),
        (16, 16, "2", "left leg hip pitch encoder"),
        (16, 16, "3", "right leg hip roll encoder"),
        (14, 14, "4", "left leg hip roll encoder"),
        (8, 8, "5", "left leg force z"),
        (8, 8, "6", "right leg force z"),
    ]
)


def _as_trace(trace: ArrayLike, name: str = "trace") -> np.ndarray:
    arr = np.asarray(trace)
    if arr.dtype.kind == "c":
        raise ValueError(f"{name} must be real-valued, got dtype {arr.dtype}")
    try:
        arr = np.asarray(arr, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a float array of shape (n_samples, n_channels); got dtype {arr.dtype}"
        ) from None
    if arr.ndim != 2:
        raise ValueError(
            f"{name} must be a float array of shape (n_samples, n_channels); got shape {arr.shape}"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        row, col = (int(i[0]) for i in np.nonzero(bad))
        raise ValueError(f"{name} must be finite; found NaN or inf at sample {row}, channel {col}")
    return arr


def _resolve_config(config: PTSConfig | None, n_channels: int, name: str) -> PTSConfig:
    if config is None:
        return PTSConfig.default(n_channels)
    if not isinstance(config, PTSConfig):
        raise ValueError(f"config must be a PTSConfig or None, got {type(config).__name__}")
    if config.n_channels != n_channels:
        raise ValueError(
            f"{name} has {n_channels} channels but config has {config.n_channels} "
            f"(labels {list(config.labels)}); give one ChannelConfig per column"
        )
    return config


def _merge(per_channel: list[np.ndarray], config: PTSConfig) -> list[tuple[int, str]]:
    """Sort all channels' changing times by (sample, channel index)."""
    events = [(int(t), c) for c, peaks in enumerate(per_channel) for t in peaks]
    events.sort()
    labels = config.labels
    return [(t, labels[c]) for t, c in events]


def phase_transfer_events(
    trace: ArrayLike, config: PTSConfig | None = None
) -> list[tuple[int, str]]:
    """Changing times of every channel with their labels, sorted by time.

    Parameters
    ----------
    trace : array, shape (n_samples, n_channels)
        Finite sensor trace, one column per channel of ``config``.
    config : PTSConfig or None, default None
        ``None``: ``PTSConfig.default(n_channels)`` (``w = n = 10``, labels ``"0", "1", ...``).

    Returns
    -------
    list of (int, str)
        ``(sample index, label)``; ties at one sample in channel order.

    Raises
    ------
    ValueError
        If ``trace`` is not a finite 2-D array, its column count differs from the config's, or
        it is shorter than some channel's ``min_length`` (the message names the channel).
    """
    arr = _as_trace(trace)
    config = _resolve_config(config, arr.shape[1], "trace")
    peaks = []
    for c, ch in enumerate(config.channels):
        if arr.shape[0] < ch.min_length:
            raise ValueError(
                f"trace has {arr.shape[0]} samples but channel {c} (label {ch.label!r}, "
                f"w={ch.w}, n={ch.n}) needs at least {ch.min_length} (w + n + max(n, w - 1)); "
                "use a longer trace or smaller windows"
            )
        scores = rsst_scores(
            arr[:, c], ch.w, ch.n, noise_floor=config.noise_floor, centre=config.centre
        )
        peaks.append(
            change_points(scores, threshold=config.threshold, min_separation=config.separation(c))
        )
    return _merge(peaks, config)


def phase_transfer_sequence(trace: ArrayLike, config: PTSConfig | None = None) -> list[str]:
    """Phase transfer sequence ``O`` of a sensor trace: the changing-time labels in time order.

    Parameters
    ----------
    trace : array, shape (n_samples, n_channels)
        Finite sensor trace (``info["sensor_trace"]`` rows stacked), one column per channel.
    config : PTSConfig or None, default None
        Windows and labels per column; ``None``: ``w = n = 10``, labels ``"0", "1", ...``.

    Returns
    -------
    list of str
        E.g. ``["4", "5", "8", "a", "0"]``.

    Raises
    ------
    ValueError
        As :func:`phase_transfer_events`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(200)
    >>> trace = np.column_stack([(t >= 120).astype(float), (t >= 60).astype(float)])
    >>> phase_transfer_sequence(trace)
    ['1', '0']
    """
    return [label for _, label in phase_transfer_events(trace, config)]


class IncrementalPTS:
    """Phase transfer sequence of a trace that arrives step by step.

    One :class:`reward_shaping.rsst._RSSTBank` for all channels: :meth:`extend` computes, in one
    numba call, only the change scores the new samples complete; :meth:`sequence` re-normalises
    (O(n_samples) per channel, no linear algebra) and picks the peaks of every channel in one
    more call, cached until the next :meth:`extend`. After any sequence of :meth:`extend` calls,
    ``sequence()`` equals ``phase_transfer_sequence(trace_so_far, config)`` exactly (the PTS
    ``O_c(t_s)`` of Eq. (7)), except that channels whose windows do not fit yet contribute no
    labels instead of raising.

    Parameters
    ----------
    config : PTSConfig or None
        ``None``: ``PTSConfig.default(n_channels)``.
    n_channels : int
        Trace columns; must equal ``config.n_channels`` when a config is given.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(200)
    >>> trace = np.column_stack([(t >= 120).astype(float), (t >= 60).astype(float)])
    >>> pts = IncrementalPTS(None, 2)
    >>> for chunk in np.array_split(trace, 9):
    ...     pts.extend(chunk)
    >>> pts.sequence() == phase_transfer_sequence(trace)
    True
    """

    def __init__(self, config: PTSConfig | None, n_channels: int) -> None:
        n_channels = _check_int("n_channels", n_channels, 1, "number of trace columns")
        self.config = _resolve_config(config, n_channels, "n_channels")
        self.n_channels = n_channels
        self._bank = _RSSTBank(
            [(ch.w, ch.n) for ch in self.config.channels],
            noise_floor=self.config.noise_floor,
            centre=self.config.centre,
        )
        self._separations = np.array(
            [self.config.separation(c) for c in range(n_channels)], dtype=np.int64
        )
        self._events: list[tuple[int, str]] | None = None

    def reset(self) -> None:
        """Start a new episode: forget all samples."""
        self._bank.reset()
        self._events = None

    @property
    def n_samples(self) -> int:
        """Samples received since the last :meth:`reset`."""
        return self._bank.n_samples

    def extend(self, samples: ArrayLike) -> None:
        """Append samples of all channels.

        Parameters
        ----------
        samples : array, shape (k, n_channels)
            Finite; ``k = 0`` is allowed (``info["sensor_trace"]`` of one step).

        Raises
        ------
        ValueError
            For a bad shape or non-finite samples, or if an Eq. (11) filter overflowed (the
            samples are then not appended).
        """
        arr = _as_trace(samples, "samples")
        if arr.shape[1] != self.n_channels:
            raise ValueError(
                f"samples must have shape (k, {self.n_channels}) (one column per channel); "
                f"got shape {arr.shape}"
            )
        if arr.shape[0] == 0:
            return
        self._bank.extend(arr, "samples")
        self._events = None

    def events(self) -> list[tuple[int, str]]:
        """``(sample index, label)`` of every changing time so far, in time order."""
        if self._events is None:
            times, channels = self._bank.events(self.config.threshold, self._separations)
            labels = self.config.labels
            self._events = [
                (t, labels[c]) for t, c in zip(times.tolist(), channels.tolist(), strict=True)
            ]
        return list(self._events)

    def sequence(self) -> list[str]:
        """The phase transfer sequence ``O_c(t_s)`` of the samples so far."""
        if self._events is None:
            self.events()
        return [label for _, label in self._events]
