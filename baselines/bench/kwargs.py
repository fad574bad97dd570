"""The kwargs a config gives each learner, shaping and task, checked by type and range first.

A config's ``learners[i].kwargs``, ``shapings[i].kwargs`` and ``tasks[i].kwargs`` (and, for a
Stable-Baselines3 learner, the yml entries of ``baselines/hyperparams/`` its cells will read)
are checked here when the config is read (:mod:`baselines.bench.config`), before any store is
opened or cell runs, so that a wrong type or an out-of-range value is one line naming its key
path and the expected form (``learners.0.kwargs.n_steps: ppo kwarg n_steps must be an int >= 1,
got 'abc'``) instead of a grid whose every cell fails.

Where the schemas come from:

* **SB3 learners** (``ppo``, ``a2c``, ``sac``, ``td3``, ``dqn``, ``sac-demo``): from the
  algorithm constructor's signature. Its parameters are the keys (as
  :func:`baselines.sb3.check_kwargs` reads them), less those lfd-bench sets itself
  (:data:`SET_BY_LFD_BENCH`: the cell's seed, ``verbose``, ``tensorboard_log``), plus
  ``n_envs`` and ``normalize`` (and ``demo_fraction`` for ``sac-demo``); a parameter's type is
  its annotation's (``int``, ``float``, ``bool``, ``str``, ``dict``, ``X | None``). Ranges
  cannot be read from a signature: they come from an explicit table, :data:`SB3_RANGES`
  (written from SB3's own checks and documentation), which also admits the forms rl-zoo3
  writes (``learning_rate: lin_0.001``, ``train_freq: [1, episode]``, ``ent_coef: auto``).
  Strings that rl-zoo3 reads as Python expressions (``policy_kwargs``, ``normalize``,
  ``replay_buffer_class``, ...) are read as data first (:func:`baselines.sb3.read_expressions`)
  and what they stand for is checked here.
* **the other learners and every shaping**: an explicit schema per name
  (:data:`LEARNER_KWARGS`, :data:`SHAPING_KWARGS`), written from the constructors' own checks
  (``QLearning``, ``BehaviourCloning``, :func:`baselines.bench.episodic.check_kwargs`, the
  ``reward_shaping`` wrappers and ``STARHMM``); ``tests/baselines/test_bench_kwargs.py`` checks
  that each names every parameter its constructor takes from a config, and that PI²'s and
  REPS's agree with :func:`baselines.bench.episodic.check_kwargs` value by value.
* **tasks**: the env constructor's annotated scalar types (:func:`check_task_kwargs`); the env
  itself, built once by the config, judges the ranges.

Values are checked by pydantic (a ``TypeAdapter`` of a strict type with ``Field`` constraints:
a bool is not an int, ``"64"`` is not a number, NaN and inf are refused), the library the
config schema already uses; only the messages are composed here, from each :class:`Kwarg`'s
``form``. The constructors keep their own checks, which run again when a cell starts.
"""

from __future__ import annotations

import inspect
import re
import types
import typing
from collections.abc import Callable
from typing import Annotated, Any, Literal, Union

from pydantic import AfterValidator, Field, Strict, TypeAdapter, ValidationError

__all__ = [
    "LEARNER_KWARGS",
    "SB3_RANGES",
    "SET_BY_LFD_BENCH",
    "SHAPING_KWARGS",
    "KeyedErrors",
    "Kwarg",
    "check_learner_kwargs",
    "check_shaping_kwargs",
    "check_task_kwargs",
    "check_yml_entry",
    "sb3_schema",
]

MAX_ENVS = 64  # SB3 sub-envs of one cell (baselines.bench.config.MAX_ENVS)


class KeyedErrors(ValueError):
    """Problems found under one key of a config: ``problems`` holds ``(sub-path, message)``
    pairs, the sub-path relative to where the error is raised (``"kwargs.n_steps"``, or ``""``
    for the key itself); :func:`baselines.bench.config.load_config` prints one line each."""

    def __init__(self, problems: list[tuple[str, str]]) -> None:
        super().__init__("; ".join(f"{p}: {m}" if p else m for p, m in problems))
        self.problems = problems


class Kwarg:
    """One keyword argument a config may set: a pydantic type and what a message calls it.

    Parameters
    ----------
    type : pydantic type
        Checked with ``TypeAdapter(type).validate_python``; strictness and ranges are in the
        type (``Annotated[int, Strict(), Field(ge=1)]``).
    form : str
        The expected form, as a message says it (``"an int >= 1"``).
    """

    def __init__(self, type: Any, form: str) -> None:
        self.type = type
        self.form = form
        self._adapter: TypeAdapter | None = None

    def check(self, value: Any) -> str | None:
        """None if ``value`` is of this form, else why not (``"must be ..., got ..."``)."""
        if self._adapter is None:
            self._adapter = TypeAdapter(self.type)
        try:
            self._adapter.validate_python(value)
        except ValidationError as err:
            why = [
                e["msg"].removeprefix("Value error, ")
                for e in err.errors()
                if e["type"] == "value_error"
            ]
            detail = f" ({why[0]})" if why else ""
            return f"must be {self.form}, got {_short(value)}{detail}"
        return None

    def __repr__(self) -> str:
        return f"Kwarg({self.form!r})"


def _short(value: Any, n: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= n else text[: n - 3] + "..."


def _range(ge: float | None, gt: float | None, le: float | None, lt: float | None) -> str:
    """`` in [0, 1]``, `` > 0``, ... (empty without bounds)."""
    lo = f"[{ge:g}" if ge is not None else f"({gt:g}" if gt is not None else None
    hi = f"{le:g}]" if le is not None else f"{lt:g})" if lt is not None else None
    if lo and hi:
        return f" in {lo}, {hi}"
    if lo:
        return f" >= {ge:g}" if ge is not None else f" > {gt:g}"
    if hi:
        return f" <= {le:g}" if le is not None else f" < {lt:g}"
    return ""


def _why(form: str, what: str) -> str:
    return f"{form} ({what})" if what else form


def _int(ge: int | None = None, le: int | None = None, what: str = "") -> Kwarg:
    """An int (not a bool) in ``[ge, le]``."""
    if ge is not None and le is not None:
        form = f"an int from {ge} to {le}"
    else:
        form = "an int" + _range(ge, None, le, None)
    return Kwarg(Annotated[int, Strict(), Field(ge=ge, le=le)], _why(form, what))


def _num(
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    what: str = "",
) -> Kwarg:
    """A finite int or float (not a bool) in the range given."""
    kind = Annotated[
        float, Strict(), Field(ge=ge, gt=gt, le=le, lt=lt, allow_inf_nan=False)
    ]  # strict float takes an int, not a bool or a string
    bounded = (ge is not None or gt is not None) and (le is not None or lt is not None)
    form = ("a number" if bounded else "a finite number") + _range(ge, gt, le, lt)
    return Kwarg(kind, _why(form, what))


def _bool(what: str = "") -> Kwarg:
    return Kwarg(Annotated[bool, Strict()], _why("true or false", what))


def _choice(*values: str, what: str = "") -> Kwarg:
    return Kwarg(Literal[values], _why(f"one of {', '.join(values)}", what))


def _or_none(k: Kwarg) -> Kwarg:
    return Kwarg(Union[k.type, None], f"{k.form}, or null")  # noqa: UP007 - a runtime type


def _mapping(what: str = "") -> Kwarg:
    return Kwarg(dict[str, Any], _why("a mapping", what))


def _none_only(instead: str) -> Kwarg:
    """A constructor argument a config cannot express (an object): only null."""
    return Kwarg(None, f"null (an object a config cannot write; {instead})")


def _schedule(k: Kwarg) -> Kwarg:
    """``k``, or rl-zoo3's linear schedule ``"lin_<x>"`` with x of ``k``'s form."""

    def start(text: str) -> str:
        try:
            x = float(text[4:])
        except ValueError:
            raise ValueError(f"{text!r} does not end in a number") from None
        why = k.check(x)
        if why is not None:
            raise ValueError(f"its start {why}")
        return text

    lin = Annotated[str, Strict(), Field(pattern=r"^lin_"), AfterValidator(start)]
    return Kwarg(Union[k.type, lin], f"{k.form}, or lin_<x> (a linear schedule from x)")  # noqa: UP007


def _positive_ints(what: str) -> Kwarg:
    kind = Annotated[list[Annotated[int, Strict(), Field(ge=1)]], Field(min_length=1)]
    return Kwarg(kind, _why("a non-empty list of ints >= 1", what))


def _distinct(v: list[int]) -> list[int]:
    if len(set(v)) != len(v):
        raise ValueError("the phases must be distinct")
    return v


def _pts_rows(rows: list[Any]) -> list[Any]:
    from reward_shaping.reference import as_pts_config

    try:
        as_pts_config(rows)
    except (TypeError, ValueError) as err:
        raise ValueError(str(err)) from None
    return rows


def _phase_range(v: tuple[int, int]) -> tuple[int, int]:
    if not 1 <= v[0] <= v[1]:
        raise ValueError(f"lo = {v[0]}, hi = {v[1]}")
    return v


def _replay_buffer(cls: Any) -> Any:
    from stable_baselines3.common.buffers import ReplayBuffer

    if not (isinstance(cls, type) and issubclass(cls, ReplayBuffer)):
        raise ValueError("not a ReplayBuffer subclass")
    return cls


def _device(text: str) -> str:
    if not re.fullmatch(r"auto|cpu|mps|cuda(:\d+)?", text):
        raise ValueError("torch device names: auto, cpu, cuda, cuda:N, mps")
    return text


_GAMMA = _num(ge=0, le=1, what="the discount")
_PROBABILITY = _num(ge=0, le=1)

#: Ranges of the SB3 constructors' parameters, by name (every algorithm with that parameter);
#: ``(class name, parameter)`` keys are one algorithm's own. A parameter not listed is checked
#: by its annotation's type alone.
SB3_RANGES: dict[str | tuple[str, str], Kwarg] = {
    "learning_rate": _schedule(_num(gt=0, what="the optimiser's step size")),
    "n_steps": _int(ge=1),
    "batch_size": _int(ge=1),
    ("PPO", "batch_size"): _int(ge=2, what="SB3 asserts batch_size > 1"),
    "n_epochs": _int(ge=1),
    "gamma": _GAMMA,
    "gae_lambda": _PROBABILITY,
    "clip_range": _schedule(_num(gt=0)),
    "clip_range_vf": _or_none(_schedule(_num(gt=0))),
    "ent_coef": _num(ge=0),
    ("SAC", "ent_coef"): Kwarg(
        Union[  # noqa: UP007 - a runtime type
            Annotated[float, Strict(), Field(ge=0, allow_inf_nan=False)],
            Annotated[str, Strict(), Field(pattern=r"^auto(_\d+(\.\d*)?([eE][-+]?\d+)?)?$")],
        ],
        "a finite number >= 0, auto, or auto_<x> (learned, from x)",
    ),
    "vf_coef": _num(ge=0),
    "max_grad_norm": _num(gt=0),
    "sde_sample_freq": _int(ge=-1, what="-1: only at the start of a rollout"),
    "rollout_buffer_class": _none_only("rollout_buffer_kwargs configure the default one"),
    "rollout_buffer_kwargs": _or_none(_mapping()),
    "target_kl": _or_none(_num(gt=0)),
    "stats_window_size": _int(ge=1),
    "policy_kwargs": _or_none(_mapping()),
    "device": Kwarg(Annotated[str, Strict(), AfterValidator(_device)], "a torch device name"),
    "rms_prop_eps": _num(gt=0),
    "buffer_size": _int(ge=1),
    "learning_starts": _int(ge=0),
    "tau": _num(gt=0, le=1, what="the soft update coefficient"),
    "train_freq": Kwarg(
        Union[  # noqa: UP007 - a runtime type
            Annotated[int, Strict(), Field(ge=1)],
            tuple[Annotated[int, Strict(), Field(ge=1)], Literal["step", "episode"]],
        ],
        "an int >= 1, or [n, step] or [n, episode]",
    ),
    "gradient_steps": _int(ge=-1, what="-1: as many as environment steps"),
    "action_noise": _none_only("set noise_type and noise_std in the yml entry"),
    "replay_buffer_class": _or_none(
        Kwarg(Annotated[Any, AfterValidator(_replay_buffer)], "a ReplayBuffer subclass")
    ),
    "replay_buffer_kwargs": _or_none(_mapping()),
    "target_update_interval": _int(ge=1),
    "target_entropy": Kwarg(
        Union[Literal["auto"], Annotated[float, Strict(), Field(allow_inf_nan=False)]],  # noqa: UP007
        "auto or a finite number",
    ),
    "policy_delay": _int(ge=1),
    "target_policy_noise": _num(ge=0),
    "target_noise_clip": _num(ge=0),
    "exploration_fraction": _PROBABILITY,
    "exploration_initial_eps": _PROBABILITY,
    "exploration_final_eps": _PROBABILITY,
}
#: Keys of an SB3 learner's kwargs that are not constructor parameters (``make_model`` reads
#: them); ``normalize`` is checked by :func:`baselines.sb3.read_expressions`.
_SB3_EXTRA: dict[str, Kwarg] = {
    "n_envs": _int(ge=1, le=MAX_ENVS, what="SB3 sub-envs"),
    "normalize": Kwarg(Any, "true, false, or a mapping of VecNormalize's kwargs"),
}
_DEMO_EXTRA: dict[str, Kwarg] = {
    "demo_fraction": _num(
        ge=0, le=1, what="the share of each mini-batch drawn from the demonstrations"
    ),
}
#: rl-zoo3 keys of a yml entry that ``make_model`` reads (checked), and those it drops.
_ZOO_CHECKED: dict[str, Kwarg] = {
    "noise_type": _or_none(_choice("normal")),
    "noise_std": _num(gt=0, what="the action noise's standard deviation"),
}
_ZOO_DROPPED = ("n_timesteps", "env_wrapper", "frame_stack", "callback", "vec_env_wrapper",
                "monitor_kwargs")  # fmt: skip
#: SB3 constructor parameters that lfd-bench sets itself in every cell, and how.
SET_BY_LFD_BENCH: dict[str, str] = {
    "env": "the cell's task",
    "seed": "the cell's seed",
    "verbose": "0",
    "tensorboard_log": "lfd-bench run --tensorboard",
    "_init_setup_model": "SB3",
}


def _from_annotation(annotation: Any) -> Kwarg | None:
    """A :class:`Kwarg` of an annotation's type (no range), or None if a config cannot write it."""
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) in (Union, types.UnionType) and type(None) in args:
        rest = [a for a in args if a is not type(None)]
        inner = _from_annotation(rest[0]) if len(rest) == 1 else None
        return None if inner is None else _or_none(inner)
    simple = {int: _int(), float: _num(), bool: _bool(), str: Kwarg(Annotated[str, Strict()],
              "a string")}  # fmt: skip
    if annotation in simple:
        return simple[annotation]
    if annotation is dict or typing.get_origin(annotation) is dict:
        return _mapping()
    return None


def _algo_class(algo: str) -> type:
    from baselines.sb3 import _algo_class as algo_class

    return algo_class(algo)


def sb3_schema(algo: str) -> dict[str, Kwarg | None]:
    """The kwargs an SB3 learner's config may give, each with its :class:`Kwarg`.

    The keys are the algorithm constructor's parameters (less :data:`SET_BY_LFD_BENCH`), its
    ``policy`` (one of the algorithm's ``policy_aliases``) and ``make_model``'s own keys.
    A parameter whose annotation a config cannot write and that :data:`SB3_RANGES` lacks maps to
    None (unchecked; the tests require there is none).
    """
    from baselines.sb3 import DEMO_ALGOS

    cls = _algo_class(algo)
    schema: dict[str, Kwarg | None] = {}
    for name, param in inspect.signature(cls.__init__).parameters.items():
        if name == "self" or name in SET_BY_LFD_BENCH:
            continue
        if name == "policy":
            schema[name] = _choice(*sorted(cls.policy_aliases), what=f"{cls.__name__} policies")
            continue
        spec = SB3_RANGES.get((cls.__name__, name)) or SB3_RANGES.get(name)
        schema[name] = spec or _from_annotation(param.annotation)  # SB3's are objects
    schema.update(_SB3_EXTRA)
    if algo in DEMO_ALGOS:
        schema.update(_DEMO_EXTRA)
    return schema


#: The kwargs of the grid's other learners (the SB3 learners': :func:`sb3_schema`).
LEARNER_KWARGS: dict[str, dict[str, Kwarg]] = {
    "random": {},
    "qlearning": {  # QLearning(alpha, epsilon), QLearning.run(n_consecutive), the runner's reading
        "n_consecutive": _int(ge=1, what="successes in a row that end the run"),
        "alpha": _num(gt=0, le=1, what="the learning rate"),
        "epsilon": _num(ge=0, le=1, what="the exploration rate"),
        "convergence": _choice(
            "exploring",
            "greedy",
            what="QLearning.run: the successes of the learning episodes, or of a greedy "
            "evaluation episode after each",
        ),
    },
    "pi2": {  # baselines.bench.episodic.check_kwargs
        "n_rollouts": _int(ge=2, what="roll-outs per update, K"),
        "noise_std": _num(gt=0, what="exploration noise in pre-squash action units"),
        "noise_decay": _num(gt=0, le=1, what="the noise's factor per update"),
        "h": _num(ge=0, what="PI²'s temperature"),
        "n_basis": _int(ge=1, what="DMP basis functions"),
        "init": _choice("demo", "zero", what="the start"),
        "early_end": _choice("worst", "absorbing", what="a failed roll-out's missing steps"),
    },
    "reps": {
        "n_rollouts": _int(ge=2, what="roll-outs per update, K"),
        "noise_std": _num(gt=0, what="the initial standard deviation"),
        "epsilon": _num(gt=0, what="the KL bound"),
        "n_basis": _int(ge=1, what="DMP basis functions"),
        "init": _choice("demo", "zero", what="the start"),
        "early_end": _choice("worst", "absorbing", what="a failed roll-out's missing steps"),
    },
    "bc": {  # BehaviourCloning
        "hidden": _positive_ints("the MLP's hidden widths"),
        "lr": _num(gt=0, what="Adam's step size"),
        "batch_size": _int(ge=1),
    },
}

_SCALE = _num(what="multiplies the shaping term")
_PHASE = _or_none(_int(ge=0, what="a 0-based phase"))
#: The kwargs of each shaping (``reward_shaping.SHAPINGS``), from its wrapper's constructor;
#: ``mode`` and ``gamma`` are set by lfd-bench (:data:`_SHAPING_SET`).
SHAPING_KWARGS: dict[str, dict[str, Kwarg]] = {
    "none": {"scale": _SCALE},
    "pts-lcs": {
        "config": _or_none(
            Kwarg(
                Annotated[list[Any], Field(min_length=1), AfterValidator(_pts_rows)],
                "rows [w, n, label] per sensor channel (Table I; w >= 2, n >= 1)",
            )
        ),
        "scale": _SCALE,
    },
    "euclidean": {"c": _num(gt=0, what="the scale c^E of Eq. (5)"), "scale": _SCALE},
    "time-warping": {"c": _num(gt=0, what="the scale c^T of Eq. (6)"), "scale": _SCALE},
    "phase-likelihood": {
        "n_phases": _or_none(_int(ge=1, what="phases of the STARHMM")),
        "goal_phase": _PHASE,
        "start_phase": _PHASE,
        "phase_order": _or_none(
            Kwarg(
                Annotated[list[Annotated[int, Strict(), Field(ge=0)]], AfterValidator(_distinct)],
                "a list of distinct phases (ints >= 0)",
            )
        ),
        "stride": _int(ge=1, what="model rate = sensor rate / stride"),
        "seed": _int(ge=0, what="the STARHMM fit's seed"),
        "phase_range": Kwarg(
            Annotated[
                tuple[Annotated[int, Strict()], Annotated[int, Strict()]],
                AfterValidator(_phase_range),
            ],
            "[lo, hi] with 1 <= lo <= hi (phase counts tried)",
        ),
        "scale": _SCALE,
    },
}
_SHAPING_SET = {
    "mode": "the shaping's modes",
    "gamma": "the learner's discount",
}


def _check(
    owner: str, schema: dict[str, Kwarg | None], values: dict[str, Any], set_by: dict[str, str]
) -> list[tuple[str, str]]:
    """``(path, message)`` of each value of ``values`` that ``schema`` refuses (keys it lacks
    are :func:`_unknown`'s)."""
    problems = []
    for key, value in values.items():
        if key in set_by:
            why = f"is set by lfd-bench ({set_by[key]}), not by a config"
        else:
            spec = schema.get(key)
            why = None if spec is None else spec.check(value)
        if why is not None:
            problems.append((f"kwargs.{key}", f"{owner} kwarg {key} {why}"))
    return problems


def _unknown(owner: str, schema: dict[str, Any], values: dict[str, Any],
             set_by: dict[str, str]) -> list[tuple[str, str]]:  # fmt: skip
    bad = sorted(k for k in values if k not in schema and k not in set_by)
    if not bad:
        return []
    allowed = ", ".join(sorted(schema)) or "none"
    return [("", f"{owner} takes no kwargs {bad}; allowed: {allowed}")]


def check_learner_kwargs(name: str, kwargs: dict[str, Any]) -> None:
    """Check a learner's config kwargs; raise :class:`KeyedErrors` naming each bad one.

    An SB3 learner's expression strings are read as data first
    (:func:`baselines.sb3.read_expressions`, whose ``ValueError`` names the key), and the
    objects they stand for are checked.

    Raises
    ------
    KeyedErrors
        One problem per unknown-keys list (at the learner) and per bad value
        (``kwargs.<key>``).
    ValueError
        From :func:`baselines.sb3.read_expressions`: an expression that is not data.
    """
    if name in LEARNER_KWARGS:
        schema: dict[str, Kwarg | None] = dict(LEARNER_KWARGS[name])
        set_by: dict[str, str] = {}
    else:
        schema, set_by = sb3_schema(name), SET_BY_LFD_BENCH
    problems = _unknown(name, schema, kwargs, set_by)
    known = {k: v for k, v in kwargs.items() if k in schema or k in set_by}
    if name not in LEARNER_KWARGS:
        from baselines.sb3 import read_expressions

        known = read_expressions(known, "kwargs")  # ValueError naming kwargs.<key>
    problems += _check(name, schema, known, set_by)
    if problems:
        raise KeyedErrors(problems)


def check_shaping_kwargs(name: str, kwargs: dict[str, Any]) -> None:
    """Check a shaping's config kwargs; raise :class:`KeyedErrors` naming each bad one."""
    schema: dict[str, Kwarg | None] = dict(SHAPING_KWARGS[name])
    problems = _unknown(name, schema, kwargs, _SHAPING_SET)
    problems += _check(name, schema, kwargs, _SHAPING_SET)
    if problems:
        raise KeyedErrors(problems)


def check_yml_entry(
    algo: str, entry: dict[str, Any], where: str, overridden: Callable[[str], bool] | None = None
) -> list[str]:
    """Messages (``<where>.<key>: ...``) for the values of an SB3 learner's yml entry (read
    with :func:`baselines.sb3.read_expressions` first) that its schema refuses, and for its keys
    that are neither the algorithm's parameters nor rl-zoo3 keys lfd-bench reads; keys
    ``overridden`` by the config's kwargs are not read, so not checked."""
    schema = {**sb3_schema(algo), **_ZOO_CHECKED}
    out = []
    for key, value in entry.items():
        if (overridden is not None and overridden(key)) or key in _ZOO_DROPPED:
            continue
        if key not in schema:
            out.append(f"{where}.{key}: not a parameter of {_algo_class(algo).__name__} nor an "
                       "rl-zoo3 key lfd-bench reads")  # fmt: skip
            continue
        spec = schema[key]
        why = None if spec is None else spec.check(value)
        if why is not None:
            out.append(f"{where}.{key} {why}")
    return out


_SCALARS = {"bool": bool, "int": int, "float": float, "str": str}


def _annotated(annotation: Any) -> Kwarg | None:
    """:func:`_from_annotation`, also of a string annotation of a scalar (``"float"``,
    ``"str | None"``: an env module written with ``from __future__ import annotations``)."""
    if not isinstance(annotation, str):
        return _from_annotation(annotation)
    parts = [p.strip() for p in annotation.split("|")]
    rest = [p for p in parts if p != "None"]
    if len(rest) != 1 or rest[0] not in _SCALARS:
        return None  # another type: the env's own checks, when it is built, judge it
    kwarg = _from_annotation(_SCALARS[rest[0]])
    return _or_none(kwarg) if kwarg is not None and len(parts) > 1 else kwarg


def check_task_kwargs(task_id: str, kwargs: dict[str, Any]) -> None:
    """Check a task's ``gym.make`` kwargs by the types the env constructor annotates.

    Only the constructor's parameters annotated with a scalar (``bool``, ``int``, ``float``,
    ``str``, optionally ``| None``) or a mapping are checked here; the env's own checks, when
    :class:`baselines.bench.config.TaskSpec` builds it once, judge the ranges and the rest
    (``gym.make``'s own kwargs, a key the env does not take).

    Raises
    ------
    KeyedErrors
        One problem per bad value, at ``kwargs.<key>``.
    """
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    entry = gym.spec(task_id).entry_point
    creator = load_env_creator(entry) if isinstance(entry, str) else entry
    if not isinstance(creator, type):
        return
    # A subclass that passes ``**kwargs`` on (``BoxLiftV1Env``) takes its parents' parameters
    # too: the first class in the method resolution order that names a key annotates it.
    params: dict[str, inspect.Parameter] = {}
    for cls in creator.__mro__:
        if "__init__" in vars(cls):
            for name, p in inspect.signature(cls.__init__).parameters.items():
                if p.kind is p.KEYWORD_ONLY or p.kind is p.POSITIONAL_OR_KEYWORD:
                    params.setdefault(name, p)
    problems = []
    for key, value in kwargs.items():
        spec = _annotated(params[key].annotation) if key in params else None
        why = None if spec is None else spec.check(value)
        if why is not None:
            problems.append((f"kwargs.{key}", f"{task_id} kwarg {key} {why}"))
    if problems:
        raise KeyedErrors(problems)
