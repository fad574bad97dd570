"""The ``lfd-bench`` config schema (pydantic), its expansion into cells, and the cell hash.

A config is a YAML mapping::

    experiment: quick                 # name in the store and of the report
    output: results/quick             # where ``report`` writes (default results/<experiment>)
    tasks: [{id: lfd_gym/SitUp-v0}]   # or "all": every id in lfd_gym.ENV_IDS
      # a Gymnasium MuJoCo id, wrapped in lfd_gym.wrappers.SensorTrace (optional sensor specs),
      # with the policy whose demonstrations give its reference (it has no teacher):
      # - {id: Hopper-v5, sensors: [qpos:thigh_joint, ...],
      #    reference: {policy: {learner: ppo, steps: 50000, seed: 0}, n_demos: 10, demo_seed: 0}}
    shapings: [{name: none}, {name: pts-lcs, modes: [paper, potential]}]   # or "all"
    learners:                         # steps: one budget, or {env id: budget} (those ids only)
      - {name: qlearning, steps: 80, kwargs: {n_consecutive: 3, convergence: greedy}}
      - {name: ppo, steps: {lfd_gym/SitUpJoint-v0: 4096}}
      - {name: sac, steps: 3000, shapings: [none]}   # only these of the grid's shapings
    seeds: 10                         # or an explicit list [0, 1, 2]; default 10 (DEFAULT_SEEDS)
    evaluation: {episodes: 10, seed: 1000000, points: 5}
    reference: {n_demos: 10, demo_seed: 0}   # a task's own `reference` replaces it
    cpu_hours: 4.8                    # optional: the grid's CPU hours (the report measures them)

Everything is validated before anything runs; :func:`load_config` turns pydantic's errors into
one :class:`ConfigError` whose lines name the key (``learners.0.name``) and the allowed values.
That includes a YAML syntax error (file, line and column), a key given twice, every
learner's and shaping's ``kwargs`` by type and range (:mod:`baselines.bench.kwargs`: one line
per bad key, ``learners.0.kwargs.n_steps``), a task's ``kwargs`` (by the env constructor's
annotated types, then each task with kwargs or sensors is built once and closed), ``seeds``
(ints only: ``true`` is not a count), the counts (at most
:data:`MAX_SEEDS` seeds below 2**32, :data:`MAX_STEPS` steps, :data:`MAX_CELLS` cells, ...), a
cell listed twice, and the SB3 settings written as Python expressions, in the config's
``kwargs`` and in the yml entries its cells will read: they are read as data
(:mod:`baselines.safe_literal`), never evaluated. ``lfd-bench run`` opens no store before.
Written with pydantic (a schema library) rather than hand-written checks, as the issue asks.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from baselines.bench.kwargs import MAX_ENVS as MAX_ENVS  # re-exported: the counts' limits
from baselines.bench.kwargs import (
    KeyedErrors,
    check_learner_kwargs,
    check_shaping_kwargs,
    check_task_kwargs,
)

__all__ = [
    "DEFAULT_SEEDS",
    "LEARNERS",
    "MODES",
    "BenchConfig",
    "Cell",
    "ConfigError",
    "cell_hash",
    "count_cells",
    "expand",
    "is_foreign",
    "load_config",
]

#: Learners of the grid: name -> one-line description (``lfd-bench list`` prints it).
LEARNERS: dict[str, str] = {
    "random": "uniform random actions (the floor of every table)",
    "qlearning": "tabular Q-learning, Eq. (1) of the PTS paper (discrete ids with state_index)",
    "ppo": "Stable-Baselines3 PPO (Box and Discrete)",
    "a2c": "Stable-Baselines3 A2C (Box and Discrete)",
    "sac": "Stable-Baselines3 SAC (Box only)",
    "td3": "Stable-Baselines3 TD3 (Box only)",
    "dqn": "Stable-Baselines3 DQN (Discrete only)",
    "pi2": "PI² (Theodorou et al. 2010, K = 10 as the apple paper) over open-loop DMPs (Box only)",
    "reps": "episodic REPS (the multi-phase paper, epsilon = 0.5) over open-loop DMPs (Box only)",
    "bc": "behaviour cloning: an MLP fitted to the action-space demonstrations (steps: gradient "
    "steps, no environment step; shaping none only)",
    "sac-demo": "SAC with the demonstrations in its replay buffer, RLPD's symmetric sampling "
    "(Ball et al. 2023), rewards relabelled by the cell's shaping (Box only)",
}
MODES = ("paper", "potential")
#: Training seeds of a grid whose config omits ``seeds`` (issue 21: enough for the report's
#: minimal detectable difference, ``baselines.bench.power``, to be useful).
DEFAULT_SEEDS = 10
#: Evaluation seeds start here by default; training seeds must stay below it.
EVAL_SEED_BASE = 1_000_000
#: Upper limits of the counts, checked before anything runs (each message states its limit):
#: seeds of a grid, one seed value (NumPy's and Gymnasium's seeds are below 2**32), a budget in
#: environment steps, evaluation episodes and points, demonstrations, SB3 sub-envs, cells.
MAX_SEEDS = 1000
SEED_LIMIT = 2**32
MAX_STEPS = 10**9
MAX_EVAL_EPISODES = 10_000
MAX_EVAL_POINTS = 1000
MAX_DEMOS = 1000
MAX_CELLS = 100_000
#: Learners of the grid that are Stable-Baselines3 algorithms (``baselines.sb3.ALGOS``).
_SB3 = ("ppo", "a2c", "sac", "td3", "dqn", "sac-demo")


class ConfigError(ValueError):
    """A config that does not validate; the message has one line per problem."""


def _env_ids() -> tuple[str, ...]:
    """Every lfd-gym id a config may name (``lfd_gym.REGISTERED_IDS``: v0 and v1)."""
    import lfd_gym

    return lfd_gym.REGISTERED_IDS


_FOREIGN_FORM = "a registered Gymnasium id whose env is a MujocoEnv (e.g. Hopper-v5)"


def is_foreign(task: str) -> bool:
    """Whether ``task`` is not an lfd-gym id (a Gymnasium MuJoCo id, run under SensorTrace)."""
    return task not in _env_ids()


def _check_task_id(v: str) -> str:
    """``v`` if it is an lfd-gym id or a Gymnasium MuJoCo id, else ``ValueError`` saying so."""
    if v in _env_ids():
        return v
    allowed = f"allowed: {', '.join(_env_ids())}, or {_FOREIGN_FORM}"
    import gymnasium as gym
    from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
    from gymnasium.envs.registration import load_env_creator

    try:
        spec = gym.spec(v)
    except gym.error.Error:
        raise ValueError(f"unknown env id {v!r}; {allowed}") from None
    creator = (
        load_env_creator(spec.entry_point)
        if isinstance(spec.entry_point, str)
        else spec.entry_point
    )
    if not (isinstance(creator, type) and issubclass(creator, MujocoEnv)):
        raise ValueError(f"env id {v!r} is registered but not a MujocoEnv; {allowed}")
    return v


def _shaping_names() -> tuple[str, ...]:
    import reward_shaping

    return tuple(reward_shaping.SHAPINGS)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PolicySpec(_Strict):
    """The demonstrating policy of a Gymnasium MuJoCo task: an SB3 learner trained without
    shaping for ``steps`` environment steps from ``seed`` (hyperparameters from
    ``baselines/hyperparams/<learner>.yml``), trained once and cached beside the store."""

    learner: Literal["ppo", "a2c", "sac", "td3"]
    steps: int = Field(gt=0, le=MAX_STEPS, description="training budget in environment steps")
    seed: int = Field(default=0, ge=0, lt=SEED_LIMIT)


class ReferenceSpec(_Strict):
    """Reference demonstrations: ``n_demos`` episodes from ``demo_seed``, of the task's teacher
    (``supported=True``) or, for a Gymnasium MuJoCo task, of ``policy`` (deterministic)."""

    n_demos: int = Field(default=10, ge=2, le=MAX_DEMOS)
    demo_seed: int = Field(default=0, ge=0)
    policy: PolicySpec | None = None

    @model_validator(mode="after")
    def _seed_range(self) -> ReferenceSpec:
        if self.demo_seed + self.n_demos > SEED_LIMIT:
            raise ValueError(
                f"demo_seed + n_demos must be at most 2**32 = {SEED_LIMIT} (the demonstrations "
                f"use seeds demo_seed, demo_seed + 1, ...), got {self.demo_seed} + {self.n_demos}"
            )
        return self


class TaskSpec(_Strict):
    """One task: a registered id, the keyword arguments of ``gym.make``, and for a Gymnasium
    MuJoCo id its ``SensorTrace`` specs (``sensors``, default ``DEFAULT_SENSORS``) and its
    ``reference`` (replacing the config's; a Gymnasium id needs ``reference.policy`` here or
    there)."""

    id: str
    kwargs: dict[str, Any] = Field(default_factory=dict)
    sensors: list[str] | None = None
    reference: ReferenceSpec | None = None

    @field_validator("id")
    @classmethod
    def _known(cls, v: str) -> str:
        return _check_task_id(v)

    @model_validator(mode="after")
    def _builds(self) -> TaskSpec:
        """Check the kwargs by the env constructor's annotated types
        (:func:`baselines.bench.kwargs.check_task_kwargs`), then build the env once with them
        (and the sensors): a bad kwarg fails here."""
        if self.sensors is not None and not is_foreign(self.id):
            raise ValueError(
                f"sensors: {self.id} records its own sensors; sensors are for a Gymnasium "
                "MuJoCo id only"
            )
        if not self.kwargs and self.sensors is None:
            return self  # a registered id with its defaults (the env tests build those)
        import gymnasium as gym

        import lfd_gym  # noqa: F401
        from lfd_gym.wrappers import SensorTrace

        check_task_kwargs(self.id, self.kwargs)  # the annotated types, one line per key
        try:
            env = gym.make(self.id, **self.kwargs)
        except Exception as err:  # whatever the env raises, as one line naming the key
            why = str(err).split(" was raised from the environment creator")[0] or repr(err)
            why = " ".join(why.split())  # one line
            named = [k for k in self.kwargs if re.search(rf"\b{re.escape(k)}\b", why)]
            where = f"kwargs.{named[0]}" if len(named) == 1 else "kwargs"
            raise ValueError(
                f"{where}: {self.id} does not build with kwargs {self.kwargs}: "
                f"{type(err).__name__}: {why}"
            ) from None
        try:
            if self.sensors is not None:
                env = SensorTrace(env, self.sensors)  # ValueError names the spec
        finally:
            env.close()
        return self


class ShapingSpec(_Strict):
    """One shaping: a ``reward_shaping.SHAPINGS`` name, its modes (a grid axis) and kwargs.

    ``kwargs`` go to the wrapper (``scale``, ``c``); ``c`` defaults to the task's c^E / c^T set
    from the supported demonstrations (``baselines.references.reference_and_scales``).
    ``none`` has a single mode whatever is written.
    """

    name: str
    modes: list[Literal["paper", "potential"]] = Field(default_factory=lambda: ["paper"])
    kwargs: dict[str, Any] = Field(default_factory=dict)

    @field_validator("name")
    @classmethod
    def _known(cls, v: str) -> str:
        names = _shaping_names()
        if v not in names:
            raise ValueError(f"unknown shaping {v!r}; allowed: {', '.join(names)}")
        return v

    @field_validator("modes")
    @classmethod
    def _modes(cls, v: list[str]) -> list[str]:
        if not v or len(set(v)) != len(v):
            raise ValueError(f"modes must be a non-empty list of distinct values of {MODES}")
        return v

    @model_validator(mode="after")
    def _kwargs(self) -> ShapingSpec:
        """Every kwarg by type and range (:mod:`baselines.bench.kwargs`): one line per bad key,
        ``shapings.<i>.kwargs.<key>``."""
        check_shaping_kwargs(self.name, self.kwargs)
        return self


class LearnerSpec(_Strict):
    """One learner: a :data:`LEARNERS` name, its budget in environment steps, its kwargs.

    ``bc``'s budget is gradient steps (it takes no environment step); ``bc`` and ``sac-demo``
    learn from ``reference.n_demos`` action-space demonstrations from ``reference.demo_seed``
    (``lfd_gym.demos.action_demos``, the id with its default kwargs, learner's condition).

    ``steps`` is one budget for every task, or a mapping ``{env id: budget}``: the learner then
    runs on those tasks only (a task's decisions can cost 0.001 s or 0.4 s of compute, so one
    budget rarely fits all). ``modes``, if given, restricts the shaping modes this learner is
    run with (``none`` always runs); ``shapings``, if given, the grid's shapings it is run with
    (e.g. ``[none]`` for a learner too dear to run every shaping at the headline tier).
    """

    name: str
    steps: int | dict[str, int] = Field(
        description=f"training budget in environment steps (at most {MAX_STEPS})"
    )
    modes: list[Literal["paper", "potential"]] | None = None
    shapings: list[str] | None = Field(default=None, min_length=1)
    kwargs: dict[str, Any] = Field(default_factory=dict)

    def runs_with(self, shaping: str, mode: str) -> bool:
        """Whether this learner runs with ``shaping`` in ``mode`` (``modes``, ``shapings``)."""
        if self.shapings is not None and shaping not in self.shapings:
            return False
        return shaping == "none" or not self.modes or mode in self.modes

    @field_validator("steps")
    @classmethod
    def _steps(cls, v: int | dict[str, int]) -> int | dict[str, int]:
        budgets = v.values() if isinstance(v, dict) else [v]
        if isinstance(v, dict):
            for k in v:
                try:
                    _check_task_id(k)
                except ValueError as err:
                    raise ValueError(f"in steps: {err}") from None
            if not v:
                raise ValueError("steps must be a positive int or a non-empty {env id: int}")
        if any(isinstance(b, bool) or b < 1 for b in budgets):
            raise ValueError(f"steps must be positive ints (environment steps), got {v}")
        if any(b > MAX_STEPS for b in budgets):
            raise ValueError(f"steps must be at most {MAX_STEPS} environment steps, got {v}")
        return v

    def budget(self, task: str) -> int | None:
        """The budget on ``task``, or None if the learner does not run there."""
        return self.steps.get(task) if isinstance(self.steps, dict) else self.steps

    @field_validator("name")
    @classmethod
    def _known(cls, v: str) -> str:
        if v not in LEARNERS:
            raise ValueError(f"unknown learner {v!r}; allowed: {', '.join(LEARNERS)}")
        return v

    @model_validator(mode="after")
    def _kwargs(self) -> LearnerSpec:
        """Every kwarg by type and range (:mod:`baselines.bench.kwargs`): one line per bad key,
        ``learners.<i>.kwargs.<key>``."""
        check_learner_kwargs(self.name, self.kwargs)
        return self


class EvalSpec(_Strict):
    """Evaluation: ``episodes`` deterministic episodes on seeds ``seed, seed + 1, ...`` (disjoint
    from the training seeds), at ``points`` evenly spaced budgets plus step 0."""

    episodes: int = Field(default=10, gt=0, le=MAX_EVAL_EPISODES)
    seed: int = Field(default=EVAL_SEED_BASE, ge=0)
    points: int = Field(default=5, gt=0, le=MAX_EVAL_POINTS)

    @model_validator(mode="after")
    def _seed_range(self) -> EvalSpec:
        if self.seed + self.episodes > SEED_LIMIT:
            raise ValueError(
                f"seed + episodes must be at most 2**32 = {SEED_LIMIT} (the evaluation seeds are "
                f"seed, seed + 1, ...), got {self.seed} + {self.episodes}"
            )
        return self


class BenchConfig(_Strict):
    """A whole grid; see the module docstring for the YAML form."""

    experiment: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    output: str | None = None
    tasks: Literal["all"] | list[TaskSpec]
    shapings: Literal["all"] | list[ShapingSpec]
    learners: list[LearnerSpec] = Field(min_length=1)
    seeds: int | list[int] = Field(default=DEFAULT_SEEDS, validate_default=True)
    evaluation: EvalSpec = Field(default_factory=EvalSpec)
    reference: ReferenceSpec = Field(default_factory=ReferenceSpec)
    #: The grid's compute, stated by its author from measured cells (issue 21: "state CPU hours
    #: per tier in the config"); the report prints the measured CPU hours beside it.
    cpu_hours: float | None = Field(default=None, gt=0)

    @field_validator("tasks", mode="after")
    @classmethod
    def _tasks(cls, v: Any) -> list[TaskSpec]:
        if v == "all":
            import lfd_gym

            return [TaskSpec(id=i) for i in lfd_gym.ENV_IDS]
        if not v:
            raise ValueError('tasks must be "all" or a non-empty list of {id, kwargs}')
        return v

    @field_validator("shapings", mode="after")
    @classmethod
    def _shapings(cls, v: Any) -> list[ShapingSpec]:
        if v == "all":
            return [ShapingSpec(name=n) for n in _shaping_names()]
        if not v:
            raise ValueError('shapings must be "all" or a non-empty list of {name, modes, kwargs}')
        return v

    @field_validator("seeds", mode="before")
    @classmethod
    def _seed_types(cls, v: Any) -> Any:
        """A count is an int and a list holds ints: ``true``, ``1.5`` or ``[true]`` is refused
        (pydantic alone would read ``true`` as the count 1)."""

        def is_int(x: Any) -> bool:
            return isinstance(x, int) and not isinstance(x, bool)

        form = "a positive count (an int) or a list of distinct ints >= 0"
        if isinstance(v, list):
            bad = [x for x in v if not is_int(x)]
            if bad:
                raise ValueError(
                    f"seeds must be {form}; the list holds {bad[0]!r} (a {type(bad[0]).__name__})"
                )
        elif not is_int(v):
            raise ValueError(f"seeds must be {form}, got {v!r} (a {type(v).__name__})")
        return v

    @field_validator("seeds", mode="after")
    @classmethod
    def _seeds(cls, v: int | list[int]) -> list[int]:
        if isinstance(v, int):
            if v < 1:
                raise ValueError(f"seeds must be a positive count or a list of ints, got {v}")
            if v > MAX_SEEDS:
                raise ValueError(f"seeds must be a count of at most {MAX_SEEDS}, got {v}")
            return list(range(v))
        if not v or len(set(v)) != len(v) or min(v) < 0:
            raise ValueError(f"seeds must be a non-empty list of distinct ints >= 0, got {v}")
        if len(v) > MAX_SEEDS:
            raise ValueError(f"seeds must list at most {MAX_SEEDS} seeds, got {len(v)}")
        if max(v) >= SEED_LIMIT:
            raise ValueError(f"seeds must be below 2**32 = {SEED_LIMIT}, got {max(v)}")
        return v

    @model_validator(mode="after")
    def _foreign_references(self) -> BenchConfig:
        for i, task in enumerate(self.tasks):
            ref = task.reference or self.reference
            if is_foreign(task.id) and ref.policy is None:
                raise ValueError(
                    f"tasks.{i}.reference.policy: {task.id} has no teacher; give the policy "
                    "whose demonstrations are its reference and its score's 1, e.g. reference: "
                    "{policy: {learner: ppo, steps: 50000, seed: 0}, n_demos: 10, demo_seed: 0}"
                )
            if not is_foreign(task.id) and task.reference and task.reference.policy:
                raise ValueError(
                    f"tasks.{i}.reference.policy: {task.id} has a teacher; a reference policy "
                    "is for a Gymnasium MuJoCo id only"
                )
        return self

    @model_validator(mode="after")
    def _learner_shapings(self) -> BenchConfig:
        names = [s.name for s in self.shapings]
        for i, learner in enumerate(self.learners):
            bad = [s for s in learner.shapings or [] if s not in names]
            if bad:
                raise ValueError(
                    f"learners.{i}.shapings: {bad} are not shapings of this grid; it has "
                    f"{', '.join(names)}"
                )
        return self

    @model_validator(mode="after")
    def _disjoint(self) -> BenchConfig:
        ev = self.evaluation
        clash = [s for s in self.seeds if ev.seed <= s < ev.seed + ev.episodes]
        if clash or max(self.seeds) >= ev.seed:
            raise ValueError(
                f"seeds must all be below evaluation.seed={ev.seed} (evaluation seeds are "
                f"disjoint from training seeds); got {sorted(self.seeds)[-3:]}"
            )
        for learner in self.learners:
            budgets = learner.steps.values() if isinstance(learner.steps, dict) else [learner.steps]
            if min(budgets) < ev.points:
                raise ValueError(
                    f"learner {learner.name}: steps={learner.steps} is below evaluation.points="
                    f"{ev.points}; the learning curve needs at least one step per point"
                )
        return self

    @model_validator(mode="after")
    def _size(self) -> BenchConfig:
        n = count_cells(self)
        if n > MAX_CELLS:
            raise ValueError(
                f"the grid has {n} cells; at most {MAX_CELLS} (fewer seeds, tasks, shapings or "
                "learners, or several configs)"
            )
        return self

    @model_validator(mode="after")
    def _hyperparams(self) -> BenchConfig:
        """The yml entries the SB3 cells (and reference policies) will read, read now."""
        from baselines.bench.kwargs import check_yml_entry
        from baselines.sb3 import load_hyperparams, read_expressions

        uses = [
            (f"learners.{i}", learner.name, task.id, tuple(sorted(learner.kwargs)))
            for i, learner in enumerate(self.learners)
            if learner.name in _SB3
            for task in self.tasks
            if learner.budget(task.id) is not None
        ]
        for i, task in enumerate(self.tasks):
            policy = (task.reference or self.reference).policy
            if policy is not None and is_foreign(task.id):
                uses.append((f"tasks.{i}.reference.policy", policy.learner, task.id, ()))
        problems = []
        for where, algo, task_id, given in dict.fromkeys(uses):
            try:
                entry = load_hyperparams(algo, task_id)
            except KeyError:
                continue  # the cell is skipped or fails with the message naming the file
            name = f"{algo}.yml[{task_id}]"
            try:
                entry = read_expressions(entry, name)
            except ValueError as err:
                problems.append(f"{where}: {err}")
                continue
            # the values the cells will read (a key the config's kwargs give is not read)
            found = check_yml_entry(algo, entry, name, overridden=given.__contains__)
            problems += [f"{where}: {msg}" for msg in found]
        if problems:
            raise ValueError("; ".join(dict.fromkeys(problems)))
        return self

    @property
    def output_dir(self) -> str:
        return self.output or os.path.join("results", self.experiment)


def _is_union_tag(part: Any) -> bool:
    return isinstance(part, str) and ("[" in part or part in ("int", "str", "float", "bool"))


def _format(err: ValidationError) -> str:
    """One line per problem: ``key.path: message``. Of the alternatives of a union (``tasks``
    is "all" or a list) only the deepest complaint is kept: it is the one about what was meant.
    A :class:`~baselines.bench.kwargs.KeyedErrors` gives one line per key it names
    (``learners.0.kwargs.n_steps``), each kept.
    """
    found = []  # (loc, message, whether it is one key's own problem: always kept)
    for e in err.errors():
        loc = tuple(str(p) for p in e["loc"] if not _is_union_tag(p))
        cause = (e.get("ctx") or {}).get("error")
        if isinstance(cause, KeyedErrors):  # one line per key below loc (kwargs.n_steps)
            found += [(loc + tuple(p for p in sub.split(".") if p), m, True)
                      for sub, m in cause.problems]  # fmt: skip
            continue
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        found.append((loc, msg, False))
    keep = [
        (loc, msg)
        for loc, msg, keyed in found
        if keyed or not any(len(o) > len(loc) and o[: len(loc)] == loc for o, _, _ in found)
    ]
    lines = [f"  {'.'.join(loc) or '<top>'}: {msg}" for loc, msg in keep]
    return "invalid lfd-bench config:\n" + "\n".join(dict.fromkeys(lines))


def _loader() -> type:
    """``yaml.SafeLoader`` that refuses a key given twice in a mapping (PyYAML keeps the last)."""
    import yaml

    class Loader(yaml.SafeLoader):
        def construct_mapping(self, node: Any, deep: bool = False) -> dict[Any, Any]:
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if isinstance(key, str | int | float | bool) and key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"the key {key!r} is given twice", key_node.start_mark
                    )
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

    return Loader


def _read_yaml(path: str | os.PathLike) -> Any:
    """The YAML document at ``path``; a syntax error is a ``ConfigError`` with line and column."""
    import yaml

    name = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.load(f, Loader=_loader())  # a SafeLoader
    except yaml.MarkedYAMLError as err:
        mark, start = err.problem_mark or err.context_mark, err.context_mark
        where = f"{name}:{mark.line + 1}:{mark.column + 1}" if mark else name
        what = err.problem or err.context or "cannot be read"
        if err.problem and err.context:
            what += f" ({err.context}"
            if start is not None and start is not mark:
                what += f" at line {start.line + 1}, column {start.column + 1}"
            what += ")"
        raise ConfigError(f"{where}: invalid YAML: {' '.join(what.split())}") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{name}: invalid YAML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(f"{name}: not UTF-8 text ({err.reason} at byte {err.start})") from None
    except RecursionError:
        raise ConfigError(f"{name}: the YAML is nested too deeply") from None


def load_config(source: str | os.PathLike | dict[str, Any]) -> BenchConfig:
    """Read and validate a config (a YAML path or a mapping), and expand it once.

    Raises
    ------
    ConfigError
        One line per problem, naming the key and the allowed values (for a YAML syntax error:
        the file, line and column).
    OSError
        If the path cannot be read (``FileNotFoundError`` if it does not exist).
    """
    if isinstance(source, dict):
        raw = source
    else:
        raw = _read_yaml(source)
        if not isinstance(raw, dict):
            raise ConfigError(f"{os.fspath(source)}: a config must be a YAML mapping")
    try:
        config = BenchConfig.model_validate(raw)
    except ValidationError as err:
        raise ConfigError(_format(err)) from None
    except RecursionError:
        raise ConfigError("invalid lfd-bench config: nested too deeply") from None
    expand(config)  # the grid lists no cell twice
    return config


@dataclass(frozen=True)
class Cell:
    """One cell of the grid, fully resolved."""

    experiment: str
    task: str
    task_kwargs: dict[str, Any]
    shaping: str
    mode: str
    shaping_kwargs: dict[str, Any]
    learner: str
    steps: int
    learner_kwargs: dict[str, Any]
    seed: int
    eval_episodes: int
    eval_seed: int
    eval_points: int
    n_demos: int
    demo_seed: int
    sensors: tuple[str, ...] | None = None
    reference_policy: dict[str, Any] | None = None
    hyperparams: dict[str, Any] | None = None
    key: str = field(default="", compare=False)

    def resolved(self) -> dict[str, Any]:
        """Everything that determines the cell's result (the experiment name excluded; the
        Gymnasium-task fields ``sensors`` and ``reference_policy`` and an SB3 learner's yml entry
        ``hyperparams`` only when set, so that the keys of the other cells are those of the
        stores written before they existed)."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("key",)}
        del d["experiment"]
        for k in ("sensors", "reference_policy", "hyperparams"):
            if d[k] is None:
                del d[k]
        return d

    @property
    def foreign(self) -> bool:
        """A Gymnasium MuJoCo task (no teacher, no success signal)."""
        return self.reference_policy is not None

    @property
    def reference_key(self) -> str:
        """The store key of the task's reference."""
        key = f"{self.task}|n_demos={self.n_demos}|demo_seed={self.demo_seed}"
        if self.foreign:
            key += "|" + json.dumps(
                {"policy": self.reference_policy, "sensors": self.sensors,
                 "kwargs": self.task_kwargs, "eval": [self.eval_seed, self.eval_episodes]},
                sort_keys=True,
            )  # fmt: skip
        return key

    @property
    def task_key(self) -> str:
        return json.dumps([self.task, self.task_kwargs], sort_keys=True)

    @property
    def label(self) -> str:
        mode = "" if self.shaping == "none" else f"[{self.mode}]"
        return f"{self.task.split('/')[-1]} {self.learner} {self.shaping}{mode} seed={self.seed}"


def cell_hash(resolved: dict[str, Any]) -> str:
    """SHA-256 (hex, 16 chars) of the canonical JSON of a cell's resolved config."""
    text = json.dumps(resolved, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def count_cells(config: BenchConfig) -> int:
    """How many cells :func:`expand` gives, without building them."""
    n = 0
    for task in config.tasks:
        for shaping in config.shapings:
            modes = ["paper"] if shaping.name == "none" else shaping.modes
            for mode in modes:
                for learner in config.learners:
                    if learner.budget(task.id) is None or not learner.runs_with(shaping.name, mode):
                        continue
                    n += len(config.seeds)
    return n


def _learner_kwargs(learner: LearnerSpec, task: str) -> dict[str, Any]:
    """A cell's learner kwargs: the config's, and for PI²/REPS the start ``init`` made explicit
    (``demo``, the papers' DMP imitated from the action-space demonstration, on the lfd-gym ids,
    which have one; ``zero`` on a Gymnasium MuJoCo id, which has none) and the early-end rule
    ``early_end`` (``worst`` unless set) made explicit, so that they are part of the cell's key."""
    kwargs = dict(learner.kwargs)
    if learner.name in ("pi2", "reps"):
        kwargs.setdefault("init", "zero" if is_foreign(task) else "demo")
        kwargs.setdefault("early_end", "worst")  # baselines.bench.episodic: part of the key
    return kwargs


def _yml_entry(learner: str, task: str) -> dict[str, Any] | None:
    """An SB3 learner's rl-zoo3 entry for ``task`` as the cell reads it (``n_timesteps``, which
    lfd-bench does not read, left out), or None (not an SB3 learner, or no entry: the cell then
    fails naming the file). Part of the cell's key (issue 21): a cell stored with other
    hyperparameters, before a yml entry was tuned, is not the same cell, and is neither reused
    from the store nor imported from committed raw cells."""
    if learner not in _SB3:
        return None
    from baselines.sb3 import load_hyperparams

    try:
        entry = load_hyperparams(learner, task)
    except KeyError:
        return None
    entry.pop("n_timesteps", None)
    return json.loads(json.dumps(entry, sort_keys=True, default=str))


def expand(config: BenchConfig) -> list[Cell]:
    """Every cell of the grid, in a fixed order (task, shaping, mode, learner, seed)."""
    cells = []
    entries: dict[tuple[str, str], dict[str, Any] | None] = {}
    for task in config.tasks:
        ref = task.reference or config.reference
        foreign = {}
        if is_foreign(task.id):
            foreign = {
                "sensors": None if task.sensors is None else tuple(task.sensors),
                "reference_policy": ref.policy.model_dump(),
            }
        for shaping in config.shapings:
            modes = ["paper"] if shaping.name == "none" else shaping.modes
            for mode in modes:
                for learner in config.learners:
                    steps = learner.budget(task.id)
                    if steps is None or not learner.runs_with(shaping.name, mode):
                        continue
                    if (learner.name, task.id) not in entries:
                        entries[learner.name, task.id] = _yml_entry(learner.name, task.id)
                    for seed in config.seeds:
                        cell = Cell(
                            experiment=config.experiment,
                            task=task.id,
                            task_kwargs=dict(task.kwargs),
                            shaping=shaping.name,
                            mode=mode,
                            shaping_kwargs=dict(shaping.kwargs),
                            learner=learner.name,
                            steps=steps,
                            learner_kwargs=_learner_kwargs(learner, task.id),
                            seed=seed,
                            eval_episodes=config.evaluation.episodes,
                            eval_seed=config.evaluation.seed,
                            eval_points=config.evaluation.points,
                            n_demos=ref.n_demos,
                            demo_seed=ref.demo_seed,
                            hyperparams=entries[learner.name, task.id],
                            **foreign,
                        )
                        cells.append(Cell(**{**cell.__dict__, "key": cell_hash(cell.resolved())}))
    keys = [c.key for c in cells]
    if len(set(keys)) != len(keys):
        raise ConfigError("invalid lfd-bench config:\n  the grid lists the same cell twice")
    return cells
