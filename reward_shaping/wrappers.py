"""Sub-goal shaping wrappers: turn a sub-goal value g of the sensor trace so far into a reward term.

Section III of the phase transfer sequence paper rewards a Q-learner at every decision with a
sub-goal reward computed from the robot's internal sensor trace since the start of the episode:

* Eq. (2): ``r(s, a, s^) = 1 + f(s^)`` at the goal at the end time, ``f(s^)`` inside the state
  space, ``-1`` on leaving the state space or failing (no sub-goal reward then);
* Eq. (3): ``f(s^) = 0`` at the start state ``s_s``, else ``f(s^) = g(s^) - f(s)``;
* Eq. (4): ``g`` is 0 (no sub-goal reward), ``g^E`` (Euclidean, Eq. (5)), ``g^T`` (time warping,
  Eq. (6)) or ``g^P`` (phase transfer sequence LCS, Eq. (7)); every ``g`` lies in ``[0, 1]``.

:class:`SubgoalShaping` implements this once for every ``g``; the subclasses only say how ``g`` is
computed: :class:`PTSLCSShaping` (Eq. (7)), :class:`EuclideanShaping` (Eq. (5)),
:class:`TimeWarpingShaping` (Eq. (6)), :class:`NoShaping` (``g = 0``) and
:class:`PhaseLikelihoodShaping` (a fifth ``g``, from the multi-phase paper's STARHMM: the
phase-transition likelihood of Section III-B, or the expected progress along the demonstrated
phases).

Two modes
---------
``mode="paper"`` is Eqs. (2)-(3) read literally. Eq. (3) subtracts the previous *f* (the previous
shaping term), not the previous ``g``, and ``f`` is 0 at the start state (the base case of the
recursion), so over an episode with sub-goal values ``g_1, g_2, ...`` after each decision::

    f_1 = g_1,  f_2 = g_2 - g_1,  f_3 = g_3 - g_2 + g_1,  f_4 = g_4 - g_3 + g_2 - g_1, ...

i.e. ``f_t + f_{t-1} = g_t``: the terms alternate and an N-step episode collects
``g_N + g_{N-2} + g_{N-4} + ...``, not ``g_N`` as a difference of potentials would. With the
paper's sit-up (two decisions) this coincides with ``g_t - g_{t-1}`` (sum ``g_2``); with its walk
(four decisions) it does not (sum ``g_2 + g_4``). It is therefore not potential-based shaping and
may change which policy is optimal. The third case of Eq. (2) is kept too: a step that ends the
episode in failure (``terminated`` with ``info["is_success"]`` false or absent) gets no sub-goal
reward (``info["shaping"] == 0``); truncation (a time limit) is not a failure. (Eq. (3)'s case
condition is printed on ``s``, not ``s^``; reading it as "the first transition gets ``f = 0``"
would discard ``g_1`` entirely, so it is read as the recursion's base case ``f(s_s) = 0``.)

``mode="potential"`` is potential-based shaping (Ng, Harada and Russell, 1999) with the potential
``Phi(s) = g(trace up to s)``: ``F = gamma * Phi(s') - Phi(s)``, where ``Phi(s_0)`` is ``g`` of the
first sample returned by ``reset``. At a *terminated* step the potential of the terminal state is
taken as 0, so every complete episode's discounted shaping sums to ``-Phi(s_0)``, a constant no
action can change: the ranking of policies by return, hence the optimal policy, is unchanged (this
holds although ``Phi`` depends on the whole trace, not only on the learner's state). At a
*truncated* step ``Phi(s') = g(s')`` is kept, because the episode was cut, not ended, and a
learner bootstraps from ``s'``. ``gamma`` must equal the learner's discount: the default 0.99 is
Stable-Baselines3's; the paper's Q-learning (Eq. (1)) uses ``lambda = 0.9``, so pass
``gamma=0.9`` there.

Sensor-trace contract
---------------------
The wrapped env exposes ``env.unwrapped.sensor_names`` (one name per channel) and returns
``info["sensor_trace"]``, a float64 array of shape ``(rows, len(sensor_names))`` whose first
``k = info["sensor_trace_len"]`` rows are the samples taken during the step (``reset`` returns
the first sample, ``k == 1``) and the rest padding (the lfd-gym envs pad every trace with 0.0
to ``max_trace_samples`` rows, so that vector envs stack them); an env without
``info["sensor_trace_len"]`` reports the ``k`` samples alone (``rows == k``). The wrapper reads
the ``k`` valid rows only (never the padding, whatever its value), passes the info on unchanged,
and appends the samples to
a buffer (amortised doubling, reused across episodes, so memory is bounded by the longest
episode), evaluates ``g`` after every ``reset`` and ``step`` (i.e. at every agent decision), adds
``scale * term`` to the reward and writes ``info["subgoal"]`` (``g``, also on reset) and
``info["shaping"]`` (the term added, after ``scale``).

Everything here is the project's own logic; the sub-goal values come from
:mod:`reward_shaping.lcs` (rapidfuzz LCS), :mod:`reward_shaping.distances` (numba DTW) and
:mod:`reward_shaping.pts`.
"""

from __future__ import annotations

import importlib
import math
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from reward_shaping.distances import DTWRows, _check_c
from reward_shaping.lcs import LabelCoder
from reward_shaping.reference import as_pts_config, as_trace

__all__ = [
    "MODES",
    "EuclideanShaping",
    "NoShaping",
    "PTSLCSShaping",
    "PhaseLikelihoodShaping",
    "SubgoalShaping",
    "TimeWarpingShaping",
]

MODES = ("paper", "potential")
_INITIAL_CAPACITY = 256  # samples; doubled on demand


class _TraceBuffer:
    """Growing (n, C) float64 buffer; ``clear`` keeps the storage for the next episode."""

    def __init__(self, n_channels: int, capacity: int = _INITIAL_CAPACITY) -> None:
        self._data = np.empty((capacity, n_channels))
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def clear(self) -> None:
        self._n = 0

    def append(self, samples: np.ndarray) -> None:
        need = self._n + samples.shape[0]
        if need > self._data.shape[0]:
            grown = np.empty((max(2 * self._data.shape[0], need), self._data.shape[1]))
            grown[: self._n] = self._data[: self._n]
            self._data = grown
        self._data[self._n : need] = samples
        self._n = need

    @property
    def capacity(self) -> int:
        return self._data.shape[0]

    def view(self) -> np.ndarray:
        out = self._data[: self._n]
        out.flags.writeable = False
        return out


class SubgoalShaping(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Base wrapper: add the shaping term of a sub-goal value g in [0, 1] of the trace so far.

    Subclasses define ``g`` by overriding :meth:`_subgoal` (from the whole trace so far) or, to
    update incrementally, :meth:`_update` (from the new samples) together with
    :meth:`_reset_subgoal`. See the module docstring for the two modes and the contract.

    Parameters
    ----------
    env : gymnasium.Env
        Env following the sensor-trace contract (``env.unwrapped.sensor_names``,
        ``info["sensor_trace"]``).
    reference : demonstration, array of shape (K, C), or None
        The reference trial: an object with ``.sensor_trace`` (e.g. ``lfd_gym.demos.Demo``) or its
        trace; ``C`` must equal ``len(env.unwrapped.sensor_names)`` and the trace must be finite.
        Only :class:`NoShaping` accepts ``None``.
    mode : {"paper", "potential"}, default "paper"
        ``"paper"``: ``f = g(s') - f(s)`` of Eq. (3), withheld on failure (Eq. (2));
        ``"potential"``: ``gamma * g(s') - g(s)`` with ``g = 0`` at terminated steps.
    gamma : float, default 0.99
        Discount of the potential mode, in [0, 1]; must equal the learner's (0.9 in the paper).
        Unused in the paper mode.
    scale : float, default 1.0
        Multiplies the shaping term.

    Attributes
    ----------
    reference : array, shape (K, C), or None
        The checked reference trace.
    subgoal : float
        ``g`` after the latest reset or step.

    Example:
        >>> import gymnasium as gym
        >>> import lfd_gym  # registers lfd_gym/SitUp-v0
        >>> from reward_shaping import NoShaping
        >>> env = NoShaping(gym.make("lfd_gym/SitUp-v0"))
        >>> _, info = env.reset(seed=0)
        >>> info["subgoal"]
        0.0
        >>> _, _, _, _, info = env.step(2)
        >>> info["shaping"], info["subgoal"]
        (0.0, 0.0)
    """

    requires_reference: bool = True

    def __init__(
        self,
        env: gym.Env,
        reference: Any = None,
        *,
        mode: str = "paper",
        gamma: float = 0.99,
        scale: float = 1.0,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self, reference=reference, mode=mode, gamma=gamma, scale=scale
        )
        gym.Wrapper.__init__(self, env)
        names = getattr(env.unwrapped, "sensor_names", None)
        if names is None:
            raise TypeError(
                f"env {env.unwrapped!r} has no sensor_names; shaping wrappers need the "
                "sensor-trace contract (env.unwrapped.sensor_names and info['sensor_trace'])"
            )
        self.n_channels = len(names)
        if reference is None:
            if self.requires_reference:
                raise ValueError(
                    f"{type(self).__name__} needs reference=: a demonstration with .sensor_trace "
                    f"or an array of shape (n_samples, {self.n_channels})"
                )
            self.reference = None
        else:
            self.reference = as_trace(reference, "reference")
            if self.reference.shape[1] != self.n_channels:
                raise ValueError(
                    f"reference has {self.reference.shape[1]} channels (trace shape "
                    f"{self.reference.shape}) but env.unwrapped.sensor_names has "
                    f"{self.n_channels}: {tuple(names)}"
                )
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        self.mode = mode
        self.gamma = float(gamma)
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"gamma must be a float in [0, 1], got {gamma!r}")
        self.scale = float(scale)
        if not math.isfinite(self.scale):
            raise ValueError(f"scale must be a finite float, got {scale!r}")
        self._buffer = _TraceBuffer(self.n_channels)
        self._previous = 0.0  # f(s) in the paper mode, Phi(s) in the potential mode
        self.subgoal = 0.0

    # ---- hooks for subclasses ------------------------------------------------------------
    def _subgoal(self, trace: np.ndarray) -> float:
        """Sub-goal value g in [0, 1] of ``trace`` (shape (k, C)), the whole trace so far."""
        raise NotImplementedError(f"{type(self).__name__} must override _subgoal or _update")

    def _update(self, samples: np.ndarray) -> float:
        """Return g after ``samples`` (shape (k, C)) were appended to :attr:`trace`."""
        return self._subgoal(self.trace)

    def _reset_subgoal(self) -> None:
        """Forget incremental state at the start of an episode (before the first ``_update``)."""

    # ---- gymnasium API ---------------------------------------------------------------------
    @property
    def trace(self) -> np.ndarray:
        """Read-only view, shape (k, C), of the sensor trace of the episode so far."""
        return self._buffer.view()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        samples = self._samples(info, "reset")
        self._buffer.clear()
        self._buffer.append(samples)
        self._reset_subgoal()
        g = self._checked(self._update(samples))
        self._previous = 0.0 if self.mode == "paper" else g
        self.subgoal = g
        info["subgoal"] = g
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        samples = self._samples(info, "step")
        self._buffer.append(samples)
        g = self._checked(self._update(samples))
        if self.mode == "paper":
            term = g - self._previous  # Eq. (3): f(s^) = g(s^) - f(s)
            self._previous = term
            if terminated and not info.get("is_success", False):
                term = 0.0  # Eq. (2): -1 alone on failure
        else:
            term = self.gamma * (0.0 if terminated else g) - self._previous
            self._previous = g
        shaping = self.scale * term
        self.subgoal = g
        info["subgoal"] = g
        info["shaping"] = shaping
        return obs, float(reward) + shaping, terminated, truncated, info

    # ---- checks ----------------------------------------------------------------------------
    def _samples(self, info: dict[str, Any], where: str) -> np.ndarray:
        if "sensor_trace" not in info:
            raise KeyError(
                f"the env's {where} info has no 'sensor_trace'; shaping wrappers need a float64 "
                f"array of shape (k, {self.n_channels}) there"
            )
        samples = np.asarray(info["sensor_trace"], dtype=np.float64)
        if samples.ndim != 2 or samples.shape[1] != self.n_channels:
            raise ValueError(
                f"info['sensor_trace'] from {where} must have shape (k, {self.n_channels}), "
                f"got {samples.shape}"
            )
        k = info.get("sensor_trace_len")
        if k is not None:  # padded: the first k rows are the samples
            if (
                isinstance(k, bool)
                or not isinstance(k, int | np.integer)
                or not (0 <= k <= samples.shape[0])
            ):
                raise ValueError(
                    f"info['sensor_trace_len'] from {where} must be an int in "
                    f"[0, {samples.shape[0]}] (the rows of info['sensor_trace']), got {k!r}"
                )
            samples = samples[: int(k)]
        if where == "reset" and samples.shape[0] == 0:
            raise ValueError("info['sensor_trace'] from reset must hold the first sample, got k=0")
        if not np.isfinite(samples).all():
            bad = "NaN" if np.isnan(samples).any() else "inf"
            first = 0 if where == "reset" else len(self._buffer)
            raise ValueError(
                f"info['sensor_trace'] from {where} (episode samples {first} on) contains {bad}; "
                "sensor traces must be finite"
            )
        return samples

    def _checked(self, g: float) -> float:
        g = float(g)
        if not 0.0 <= g <= 1.0:  # also rejects NaN
            raise ValueError(f"{type(self).__name__} produced sub-goal value {g}, not in [0, 1]")
        return g


class NoShaping(SubgoalShaping):
    """No sub-goal reward: ``g = 0`` and ``info["shaping"] == 0`` (Eq. (4), first case).

    Exists so that the unshaped condition goes through the same wrapper and ``info`` keys as the
    shaped ones. ``reference`` is optional and, if given, checked like the other wrappers'.

    Parameters
    ----------
    env, reference, mode, gamma, scale
        As in :class:`SubgoalShaping`; they change nothing since ``g = 0``.

    Example:
        >>> import gymnasium as gym
        >>> import lfd_gym
        >>> import reward_shaping
        >>> env = reward_shaping.make("none", gym.make("lfd_gym/SitUp-v0"))
        >>> _, info = env.reset(seed=0)
        >>> _, reward, _, _, info = env.step(0)
        >>> info["shaping"]
        0.0
    """

    requires_reference = False

    def _update(self, samples: np.ndarray) -> float:
        return 0.0


class PTSLCSShaping(SubgoalShaping):
    """Phase transfer sequence sub-goal: ``g = |LCS(O_r, O_c(t_s))| / |O_r|`` (Eq. (7)).

    The reference PTS ``O_r`` is computed once, at construction, with
    ``reward_shaping.pts.phase_transfer_sequence``; the current PTS ``O_c(t_s)`` is kept up to
    date with ``reward_shaping.pts.IncrementalPTS`` (equal to the offline PTS of the whole trace
    at episode end), and the LCS comes from rapidfuzz.

    Parameters
    ----------
    env, reference, mode, gamma, scale
        As in :class:`SubgoalShaping`.
    config : PTSConfig, rows (w, n, label) per channel, or None, default None
        PTS configuration (RSST windows and label per channel, Table I); ``None`` takes
        ``env.unwrapped.pts_config`` if the env has one, else the PTS module's default. Rows go
        through ``PTSConfig.from_rows`` (:func:`reward_shaping.reference.as_pts_config`).

    Raises
    ------
    ValueError
        If the reference's PTS is empty (no phase transition found: too short a trace for the
        RSST windows, or a flat one), since ``g`` would then be 0 for every trial.

    Example:
        >>> import gymnasium as gym
        >>> import lfd_gym
        >>> from lfd_gym.demos import collect
        >>> from reward_shaping import PTSLCSShaping, select_reference
        >>> demos = list(collect("lfd_gym/SitUp-v0", 3, 0, supported=True))
        >>> env = PTSLCSShaping(gym.make("lfd_gym/SitUp-v0"), demos[select_reference(demos)])
        >>> _, info = env.reset(seed=0)
        >>> _, reward, terminated, truncated, info = env.step(1)
        >>> 0.0 <= info["subgoal"] <= 1.0
        True
    """

    def __init__(
        self,
        env: gym.Env,
        reference: Any,
        *,
        config: Any = None,
        mode: str = "paper",
        gamma: float = 0.99,
        scale: float = 1.0,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self, reference=reference, config=config, mode=mode, gamma=gamma, scale=scale
        )
        super().__init__(env, reference, mode=mode, gamma=gamma, scale=scale)
        pts = importlib.import_module("reward_shaping.pts")
        if config is None:
            config = getattr(env.unwrapped, "pts_config", None)
        self.config = as_pts_config(config)
        self.reference_pts: list[str] = list(
            pts.phase_transfer_sequence(self.reference, self.config)
        )
        if not self.reference_pts:
            raise ValueError(
                f"reference (trace shape {self.reference.shape}) has an empty phase transfer "
                f"sequence under config={self.config!r}: PTS-LCS shaping would be 0 for every "
                "trial; use a longer or livelier reference or another config"
            )
        self._coder = LabelCoder(self.reference_pts)
        self._pts = pts.IncrementalPTS(self.config, self.n_channels)

    def _reset_subgoal(self) -> None:
        self._pts.reset()

    def _update(self, samples: np.ndarray) -> float:
        self._pts.extend(samples)
        return self._coder.lcs(self._pts.sequence()) / len(self.reference_pts)


class EuclideanShaping(SubgoalShaping):
    """Euclidean sub-goal: ``g = 1 / (1 + c * sum_i ||x_i^c(0..t_s) - x_i^r(0..t_s)||)`` (Eq. (5)).

    Updated incrementally (running sums of squared differences per channel, O(k_new * C) per
    step); equal, up to rounding, to :func:`reward_shaping.distances.euclidean_index` of the trace
    so far. A reference shorter than the episode is padded with its last sample.

    Parameters
    ----------
    env, reference, mode, gamma, scale
        As in :class:`SubgoalShaping`.
    c : float, default 1.0
        The scale ``c^E`` (> 0); the paper gives no value. ``g`` is 1/2 where the summed distance
        is ``1 / c``, so choose ``c`` near 1 / (a typical distance of a good trial).

    Example:
        >>> import gymnasium as gym
        >>> import lfd_gym
        >>> from lfd_gym.demos import collect
        >>> from reward_shaping import EuclideanShaping
        >>> demo = next(iter(collect("lfd_gym/SitUp-v0", 1, 0, supported=True)))
        >>> env = EuclideanShaping(gym.make("lfd_gym/SitUp-v0"), demo, c=0.1, mode="potential")
        >>> _, info = env.reset(seed=0)
        >>> 0.0 < info["subgoal"] <= 1.0
        True
    """

    def __init__(
        self,
        env: gym.Env,
        reference: Any,
        *,
        c: float = 1.0,
        mode: str = "paper",
        gamma: float = 0.99,
        scale: float = 1.0,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self, reference=reference, c=c, mode=mode, gamma=gamma, scale=scale
        )
        self.c = _check_c(c)
        super().__init__(env, reference, mode=mode, gamma=gamma, scale=scale)
        self._squares = np.zeros(self.n_channels)
        self._last = self.reference.shape[0] - 1

    def _reset_subgoal(self) -> None:
        self._squares[:] = 0.0

    def _update(self, samples: np.ndarray) -> float:
        stop = len(self._buffer)
        idx = np.minimum(np.arange(stop - samples.shape[0], stop), self._last)
        diff = samples - self.reference[idx]
        self._squares += np.einsum("kc,kc->c", diff, diff)
        return 1.0 / (1.0 + self.c * float(np.sqrt(self._squares).sum()))


class TimeWarpingShaping(SubgoalShaping):
    """Time-warping sub-goal: ``g = 1 / (1 + c * sum_i DTW(x_i^c(0..t_s), x_i^r))`` (Eq. (6)).

    The current trace so far is warped against the whole reference (no band, as in the paper).
    Rather than recomputing the DTW of the whole trace at every step (O(k * K * C)), the last row of
    each channel's cumulative cost matrix is kept and extended by the new samples
    (O(k_new * K * C) per step, numba); the result is exactly
    :func:`reward_shaping.distances.time_warping_index` of the trace so far.

    Parameters
    ----------
    env, reference, mode, gamma, scale
        As in :class:`SubgoalShaping`.
    c : float, default 1.0
        The scale ``c^T`` (> 0); the paper gives no value. ``g`` is 1/2 where the summed DTW
        distance is ``1 / c``.

    Example:
        >>> import gymnasium as gym
        >>> import lfd_gym
        >>> from lfd_gym.demos import collect
        >>> import reward_shaping
        >>> demo = next(iter(collect("lfd_gym/SitUp-v0", 1, 0, supported=True)))
        >>> env = reward_shaping.make("time-warping", gym.make("lfd_gym/SitUp-v0"), reference=demo)
        >>> _, info = env.reset(seed=0)
        >>> _, _, _, _, info = env.step(1)
        >>> 0.0 < info["subgoal"] <= 1.0
        True
    """

    def __init__(
        self,
        env: gym.Env,
        reference: Any,
        *,
        c: float = 1.0,
        mode: str = "paper",
        gamma: float = 0.99,
        scale: float = 1.0,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self, reference=reference, c=c, mode=mode, gamma=gamma, scale=scale
        )
        self.c = _check_c(c)
        super().__init__(env, reference, mode=mode, gamma=gamma, scale=scale)
        self._rows = DTWRows(self.reference)

    def _reset_subgoal(self) -> None:
        self._rows.reset()

    def _update(self, samples: np.ndarray) -> float:
        return 1.0 / (1.0 + self.c * self._rows.extend(samples))


_MODEL_CACHE: dict[tuple[Any, ...], tuple[Any, tuple[int, ...]]] = {}
_MODEL_CACHE_SIZE = 8  # fitted models kept, so the sub-envs of a vector env fit once


def _fitting_traces(reference: Any) -> list[np.ndarray]:
    """The sensor traces a phase model is fitted on (see :class:`PhaseLikelihoodShaping`)."""

    def one(item: Any, name: str) -> np.ndarray:
        full = getattr(item, "full_trace", None)  # a Demo: the whole episode, as the filter sees
        return as_trace(item if full is None else full, name)

    if hasattr(reference, "sensor_trace") or isinstance(reference, np.ndarray):
        return [one(reference, "reference")]
    try:
        items = list(reference)
    except TypeError:
        raise ValueError(
            "reference must be a fitted STARHMM, a DemoSet or list of demonstrations, or a "
            f"sensor trace of shape (n_samples, n_channels); got {type(reference).__name__}"
        ) from None
    if not items:
        raise ValueError("reference is empty; pass at least one demonstration")
    if not hasattr(items[0], "sensor_trace") and np.ndim(items[0]) == 1:
        return [as_trace(reference, "reference")]  # a nested list holding one trace
    successful = [it for it in items if getattr(it, "success", True)]
    chosen = successful or items  # the supported, successful demonstrations if flagged so
    return [one(it, f"reference[{n}]") for n, it in enumerate(chosen)]


def demonstrated_phase_order(model: Any, traces: list[np.ndarray]) -> tuple[int, ...]:
    """Phases sorted by when they occur in the demonstrations (Viterbi paths).

    Each phase's position is the mean, over the demonstrations' samples labelled with it, of the
    normalised time ``t / (T - 2)``; phases never visited go last, by index.

    Parameters
    ----------
    model : reward_shaping.starhmm.STARHMM
        Fitted on sensor traces (no actions).
    traces : list of arrays, shape (T, C)
        The demonstrations' traces (at the model's rate).

    Returns
    -------
    tuple of int
        Phase indices, earliest first.
    """
    k = model.n_phases_
    total, count = np.zeros(k), np.zeros(k)
    for trace in traces:
        path = model.predict(trace)
        t = np.linspace(0.0, 1.0, len(path))
        np.add.at(total, path, t)
        np.add.at(count, path, 1.0)
    when = np.where(count > 0, total / np.maximum(count, 1.0), 2.0 + np.arange(k))
    return tuple(int(i) for i in np.argsort(when, kind="stable"))


class PhaseLikelihoodShaping(SubgoalShaping):
    """Phase-model sub-goal from a STARHMM (multi-phase paper, Sections II and III-B).

    A :class:`reward_shaping.starhmm.STARHMM` is fitted to the reference's sensor traces (or
    given, fitted) and followed online, sample by sample, by its forward filter
    (:class:`reward_shaping.starhmm.OnlineFilter`), which gives after each sample ``s_{t+1}``
    the next-phase distribution ``q_t(j) = p(rho_{t+1} = j | s_{0:t+1}) = sum_i p(rho_t = i |
    s_{0:t+1}) p(rho_{t+1} = j | s_{t+1}, rho_t = i)``. The sub-goal value ``g`` is, at every
    decision, with ``q`` the distribution after the step's last (model-rate) sample:

    * **goal phase** (``goal_phase`` given; the box lift's transitions): the paper's reward for
      reaching ``rho_g``, "the probability of transitioning to the goal phase
      ``p(rho_{t+1} = rho_g | s_{t+1}, rho_t)``, discounted over time by the probability of
      transitioning to a phase other than ``rho_0`` or ``rho_g``" (Section III-B)::

          g = q_t(rho_g) * prod_{tau <= t} (1 - sum_{j not in {rho_0, rho_g}} q_tau(j))

      over the model-rate samples ``tau`` of the episode so far (``rho_0 = start_phase``, default
      the most likely phase at ``reset``);
    * **progress** (no ``goal_phase``; tasks without contact phases: sit-up, walk, apple): the
      expected position along the demonstrated phase order of the phase the robot is in,
      ``g = sum_j p(rho_t = j | s_{0:t+1}) v_j`` (the filtered phase of the latest transition)
      with ``v_j = rank_j / (kappa - 1)`` and ``rank_j`` the place of phase ``j`` in
      ``phase_order`` (default :func:`demonstrated_phase_order` of the fitting traces: the
      phases sorted by their mean normalised time in the demonstrations' Viterbi paths). The
      filtered rather than the next-phase distribution ``q_t``: ``q_t`` rises as soon as the
      state meets a phase's exit conditions, so a trial that stalls there (the unsupported
      failure) would keep the credit of the next phase without ever moving like it.

    Both lie in ``[0, 1]``. The model's state is the sensor sample (no actions; the features are
    the samples themselves, or the model's ``feature_fn``). ``stride`` takes every
    ``stride``-th sample of the episode (counted from the reset sample) for fitting and
    filtering, to run the model at a lower rate than the sensors.

    Parameters
    ----------
    env, mode, gamma, scale
        As in :class:`SubgoalShaping`.
    reference : STARHMM, DemoSet, list of demonstrations or traces, demonstration, or array
        A fitted STARHMM on ``len(sensor_names)`` channels without actions, or what to fit one
        on: a demonstration's ``full_trace`` (the whole episode from ``reset``, as the filter sees
        it) or ``.sensor_trace``, or an array of shape (K, C); of a collection, the successful
        demonstrations (all if none is flagged successful).
    n_phases : int or None, default None
        Phases of the fitted model; ``None``: chosen by the paper's clustering criterion.
    goal_phase : int or None, default None
        ``rho_g`` (0-based); ``None`` selects the progress value.
    start_phase : int or None, default None
        ``rho_0`` of the goal-phase value; default the most likely phase at each ``reset``.
    phase_order : sequence of int or None, default None
        Order of the phases for the progress value; required with a STARHMM reference and no
        ``goal_phase`` (there are no demonstrations to read it from).
    stride : int, default 1
        Model rate = sensor rate / ``stride``.
    seed : int, default 0
        Seed of the STARHMM fit.
    phase_range : (int, int), default (2, 8)
        Phase counts tried when ``n_phases is None``.

    Attributes
    ----------
    model : STARHMM
        The phase model (fitted ones are cached per reference and arguments, so the sub-envs of
        a vector env share one fit).
    phase_order : tuple of int
    progress_values : array, shape (kappa,)
        ``v_j``.

    Example:
        >>> import gymnasium as gym
        >>> import lfd_gym
        >>> from lfd_gym.demos import collect
        >>> import reward_shaping
        >>> demos = collect("lfd_gym/SitUp-v0", 2, 0, supported=True)
        >>> env = reward_shaping.make("phase-likelihood", gym.make("lfd_gym/SitUp-v0"),
        ...                           reference=demos, n_phases=3)
        >>> _, info = env.reset(seed=0)
        >>> _, _, _, _, info = env.step(1)
        >>> 0.0 <= info["subgoal"] <= 1.0
        True
    """

    requires_reference = False  # checked here: the reference need not be one trace

    def __init__(
        self,
        env: gym.Env,
        reference: Any,
        *,
        n_phases: int | None = None,
        goal_phase: int | None = None,
        start_phase: int | None = None,
        phase_order: Any = None,
        stride: int = 1,
        seed: int = 0,
        phase_range: tuple[int, int] = (2, 8),
        mode: str = "paper",
        gamma: float = 0.99,
        scale: float = 1.0,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self,
            reference=reference,
            n_phases=n_phases,
            goal_phase=goal_phase,
            start_phase=start_phase,
            phase_order=phase_order,
            stride=stride,
            seed=seed,
            phase_range=phase_range,
            mode=mode,
            gamma=gamma,
            scale=scale,
        )
        super().__init__(env, None, mode=mode, gamma=gamma, scale=scale)
        starhmm = importlib.import_module("reward_shaping.starhmm")
        if isinstance(stride, bool) or not isinstance(stride, int | np.integer) or stride < 1:
            raise ValueError(f"stride must be a positive int, got {stride!r}")
        self.stride = int(stride)
        if reference is None:
            raise ValueError(
                "PhaseLikelihoodShaping needs reference=: a fitted STARHMM, demonstrations, or a "
                f"sensor trace of shape (n_samples, {self.n_channels})"
            )
        if isinstance(reference, starhmm.STARHMM):
            self.model = reference
            self._check_model()
            order = None
        else:
            traces = [t[:: self.stride] for t in _fitting_traces(reference)]
            for n, t in enumerate(traces):
                if t.shape[1] != self.n_channels:
                    raise ValueError(
                        f"reference has {t.shape[1]} channels (trace {n}, shape {t.shape}) but "
                        f"env.unwrapped.sensor_names has {self.n_channels}"
                    )
                if len(t) < 2:
                    raise ValueError(
                        f"reference trace {n} has {len(t)} samples at stride {self.stride}; "
                        "a phase model needs at least 2 per trace"
                    )
            self.reference = traces[0]
            self.model, order = self._fit(starhmm, traces, n_phases, seed, phase_range)
        k = self.model.n_phases_
        self.goal_phase = self._phase_arg(goal_phase, "goal_phase")
        self.start_phase = self._phase_arg(start_phase, "start_phase")
        if phase_order is not None:
            order = tuple(int(i) for i in phase_order)
            if sorted(order) != list(range(k)):
                raise ValueError(
                    f"phase_order must be a permutation of range({k}), got {phase_order!r}"
                )
        elif order is None and self.goal_phase is None:
            raise ValueError(
                "with a STARHMM reference and no goal_phase, pass phase_order= (the phases in "
                "their demonstrated order, e.g. from demonstrated_phase_order)"
            )
        self.phase_order = order if order is not None else tuple(range(k))
        self.progress_values = np.empty(k)
        self.progress_values[list(self.phase_order)] = np.arange(k) / max(k - 1, 1)
        self._filter = self.model.online()
        self._reset_subgoal()

    def _phase_arg(self, value: Any, name: str) -> int | None:
        if value is None:
            return None
        k = self.model.n_phases_
        if isinstance(value, bool) or int(value) != value or not 0 <= value < k:
            raise ValueError(f"{name} must be an int in [0, {k}) (0-based phase), got {value!r}")
        return int(value)

    def _check_model(self) -> None:
        m = self.model
        if not hasattr(m, "W_"):
            raise ValueError("reference is a STARHMM that is not fitted; fit or load it first")
        if m.d_s_ != self.n_channels or m.d_a_ != 0:
            raise ValueError(
                f"reference STARHMM has states of {m.d_s_} dims and actions of {m.d_a_}; the "
                f"shaping needs {self.n_channels} (the sensor channels) and 0"
            )

    def _fit(self, starhmm, traces, n_phases, seed, phase_range):
        import hashlib

        digest = hashlib.sha1()
        for t in traces:
            digest.update(np.asarray(t.shape).tobytes())
            digest.update(np.ascontiguousarray(t).tobytes())
        key = (digest.hexdigest(), n_phases, int(seed), tuple(phase_range))
        if key not in _MODEL_CACHE:
            model = starhmm.STARHMM(n_phases, seed=int(seed), phase_range=tuple(phase_range))
            model.fit(traces)
            if len(_MODEL_CACHE) >= _MODEL_CACHE_SIZE:
                _MODEL_CACHE.pop(next(iter(_MODEL_CACHE)))
            _MODEL_CACHE[key] = (model, demonstrated_phase_order(model, traces))
        return _MODEL_CACHE[key]

    def _reset_subgoal(self) -> None:
        self._filter.reset()
        self._seen = 0
        self._survival = 1.0
        self._rho0 = self.start_phase
        self._g = 0.0

    def _update(self, samples: np.ndarray) -> float:
        first = (-self._seen) % self.stride
        self._seen += len(samples)
        rows = samples[first :: self.stride]
        if len(rows) == 0:
            return self._g
        pred, filt = self._filter.update(rows)
        if self.goal_phase is None:
            g = float(filt[-1] @ self.progress_values)
        else:
            if self._rho0 is None:  # the most likely phase at reset
                self._rho0 = int(np.argmax(pred[0]))
            keep = pred[:, self.goal_phase].copy()
            if self._rho0 != self.goal_phase:
                keep += pred[:, self._rho0]
            self._survival *= float(np.prod(np.clip(keep, 0.0, 1.0)))
            g = float(pred[-1, self.goal_phase]) * self._survival
        self._g = min(max(g, 0.0), 1.0)  # rounding only: g is a convex combination in [0, 1]
        return self._g
