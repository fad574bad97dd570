"""Hyperparameter expressions read as data, never executed.

rl-zoo3's yml files write some settings as Python source (``policy_kwargs: "dict(log_std_init=-2,
activation_fn=nn.ReLU, net_arch=dict(pi=[256], vf=[256]))"``, ``normalize: "dict(norm_obs=True,
norm_reward=False)"``, ``monitor_kwargs``), and rl-zoo3 passes them to ``eval``. lfd-bench reads
the same files and the users' configs, so any string there could run code
(``"__import__('os').system(...)"``). Configs are data: :func:`parse_expression` reads such a
string without evaluating it.

It is hand-written because :func:`ast.literal_eval` cannot express what the files hold: neither
``dict(key=value)`` calls nor names such as ``nn.ReLU``. The string is parsed with
``ast.parse(text, mode="eval")`` and its tree is walked, allowing only

* literals: numbers, strings, ``True``, ``False``, ``None``, tuples, lists, dicts (no ``**``),
  and a unary minus or plus on a number;
* calls of ``dict(...)`` with keyword arguments only;
* the dotted names of :data:`ALLOWED_NAMES` (torch activations and optimizers, as rl-zoo3's own
  files write them), imported only when they are met;
* ``get_class_by_name('<module>.<Class>')`` (rl-zoo3's helper, in scope of its ``eval``) of the
  classes of :data:`ALLOWED_CLASSES` only, with one string argument: how a yml names a class of
  this project (``sac_demo.yml``'s ``replay_buffer_class``), imported only when it is met.

Anything else (another call, a name, an attribute of anything else, a subscript, an operator,
a lambda, a comprehension, ...) is a ``ValueError`` naming the key and what is allowed. A YAML
mapping is data already: :func:`resolve` keeps it, turning only its strings that are allowed
names (``activation_fn: nn.ReLU``) into the objects.
"""

from __future__ import annotations

import ast
import importlib
from typing import Any

__all__ = ["ALLOWED", "ALLOWED_CLASSES", "ALLOWED_NAMES", "parse_expression", "resolve"]

_ACTIVATIONS = (
    "ReLU", "Tanh", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Softplus", "SELU", "CELU",
    "Mish", "Hardtanh", "Identity",
)  # fmt: skip
_OPTIMIZERS = ("Adam", "AdamW", "SGD", "RMSprop")
#: Dotted name -> (module, attribute) of every name an expression may use.
ALLOWED_NAMES: dict[str, tuple[str, str]] = {
    **{f"{p}.{a}": ("torch.nn", a) for p in ("nn", "th.nn", "torch.nn") for a in _ACTIVATIONS},
    **{f"{p}.{o}": ("torch.optim", o) for p in ("th.optim", "torch.optim") for o in _OPTIMIZERS},
    "RMSpropTFLike": ("stable_baselines3.common.sb2_compat.rmsprop_tf_like", "RMSpropTFLike"),
    "HerReplayBuffer": ("stable_baselines3", "HerReplayBuffer"),
}
#: ``get_class_by_name`` argument -> (module, attribute) of every class it may name.
ALLOWED_CLASSES: dict[str, tuple[str, str]] = {
    "baselines.demo_replay.DemoReplayBuffer": ("baselines.demo_replay", "DemoReplayBuffer"),
}
#: What an expression may hold, for the messages.
ALLOWED = (
    "numbers, strings, True/False/None, tuples, lists, dicts, unary minus, dict(key=value, ...) "
    f"and the names nn.<{'|'.join(_ACTIVATIONS)}> (also th.nn., torch.nn.), "
    f"th.optim.<{'|'.join(_OPTIMIZERS)}> (also torch.optim.), RMSpropTFLike, HerReplayBuffer, "
    f"get_class_by_name('<{'|'.join(ALLOWED_CLASSES)}>')"
)
#: Longest expression read (the shipped ones are under 200 characters).
MAX_LENGTH = 10_000
#: Prefixes of the allowed names: a mapping's string with one of them must be an allowed name.
_NAME_PREFIXES = ("nn.", "th.", "torch.")


def _short(text: str, n: int = 80) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _load(name: str) -> Any:
    module, attr = ALLOWED_NAMES[name]
    return getattr(importlib.import_module(module), attr)


def _dotted(node: ast.expr) -> str | None:
    """``a.b.c`` for a chain of attributes over a name, else None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    return ".".join([node.id, *reversed(parts)])


class _Reader:
    """Walks one expression's tree; every refusal names ``key`` and the offending source."""

    def __init__(self, key: str, source: str) -> None:
        self.key = key
        self.source = source

    def refuse(self, node: ast.AST, what: str) -> ValueError:
        text = _short(ast.get_source_segment(self.source, node) or type(node).__name__)
        return ValueError(f"{self.key}: {what} {text!r} is not allowed; allowed: {ALLOWED}")

    def read(self, node: ast.expr) -> Any:
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool | int | float | str) or node.value is None:
                return node.value
            raise self.refuse(node, f"the constant (a {type(node.value).__name__})")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            value = self.read(node.operand)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise self.refuse(node, "a sign on a non-number")
            return -value if isinstance(node.op, ast.USub) else value
        if isinstance(node, ast.Tuple):
            return tuple(self.read(e) for e in node.elts)
        if isinstance(node, ast.List):
            return [self.read(e) for e in node.elts]
        if isinstance(node, ast.Dict):
            out = {}
            for k, v in zip(node.keys, node.values, strict=True):
                if k is None:
                    raise self.refuse(v, "a ** unpacking")
                key = self.read(k)
                try:
                    hash(key)
                except TypeError:
                    raise self.refuse(k, "an unhashable dict key") from None
                out[key] = self.read(v)
            return out
        if isinstance(node, ast.Call):
            if isinstance(node.func, ast.Name) and node.func.id == "get_class_by_name":
                arg = node.args[0] if len(node.args) == 1 and not node.keywords else None
                if isinstance(arg, ast.Constant) and arg.value in ALLOWED_CLASSES:
                    module, attr = ALLOWED_CLASSES[arg.value]
                    return getattr(importlib.import_module(module), attr)
                raise self.refuse(node, "the call")
            if not (isinstance(node.func, ast.Name) and node.func.id == "dict"):
                raise self.refuse(node, "the call")
            if node.args or any(kw.arg is None for kw in node.keywords):
                raise self.refuse(node, "dict() with positional or ** arguments")
            return {kw.arg: self.read(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Name | ast.Attribute):
            name = _dotted(node)
            if name in ALLOWED_NAMES:
                return _load(name)
            raise self.refuse(node, "the name")
        raise self.refuse(node, f"the {type(node).__name__} expression")


def parse_expression(text: str, key: str) -> Any:
    """The value of an rl-zoo3-style expression string, read as data (nothing is evaluated).

    Parameters
    ----------
    text : str
        E.g. ``"dict(net_arch=[64, 64], activation_fn=nn.ReLU)"``.
    key : str
        Where it came from (``ppo.policy_kwargs``); every message starts with it.

    Raises
    ------
    ValueError
        If ``text`` is not an expression or holds anything but :data:`ALLOWED`.
    """
    source = text.strip()  # as eval does; ast.parse refuses an indented expression
    if len(source) > MAX_LENGTH:
        raise ValueError(f"{key}: the expression is {len(source)} characters; at most {MAX_LENGTH}")
    try:
        tree = ast.parse(source, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as err:
        why = getattr(err, "msg", None) or str(err) or type(err).__name__
        msg = f"{key}: {_short(text)!r} is not an expression ({why}); allowed: {ALLOWED}"
        raise ValueError(msg) from None
    try:
        return _Reader(key, source).read(tree.body)
    except RecursionError:
        raise ValueError(f"{key}: the expression is nested too deeply") from None


def resolve(value: Any, key: str) -> Any:
    """A setting that may be an expression string or YAML data, as the object it stands for.

    A string is read by :func:`parse_expression`. A mapping, list or tuple is kept as it is,
    except that its strings that are :data:`ALLOWED_NAMES` become the objects they name
    (``{activation_fn: nn.ReLU}``); a string that starts like one (``nn.``, ``th.``,
    ``torch.``) but is not one is a ``ValueError`` naming the key. Other values are returned
    as they are.
    """
    if isinstance(value, str):
        return parse_expression(value, key)
    return _names(value, key)


def _names(value: Any, key: str) -> Any:
    if isinstance(value, dict):
        return {k: _names(v, f"{key}.{k}") for k, v in value.items()}
    if isinstance(value, list | tuple):
        return type(value)(_names(v, f"{key}.{i}") for i, v in enumerate(value))
    if isinstance(value, str):
        if value in ALLOWED_NAMES:
            return _load(value)
        if value.startswith(_NAME_PREFIXES):
            raise ValueError(f"{key}: {value!r} is not an allowed name; allowed: {ALLOWED}")
    return value
