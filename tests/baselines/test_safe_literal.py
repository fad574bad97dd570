"""Configs are data: the rl-zoo3 expression strings are read, never executed; the shipped ymls
read to the values rl-zoo3's ``eval`` gives them."""

from __future__ import annotations

import glob
import os

import pytest
import torch.nn as nn
import yaml

from baselines.demo_replay import DemoReplayBuffer
from baselines.safe_literal import ALLOWED_CLASSES, ALLOWED_NAMES, parse_expression, resolve
from baselines.sb3 import EXPRESSION_KEYS, HYPERPARAMS_DIR, load_hyperparams, read_expressions

ZOO_PPO = (
    "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, "
    "net_arch=dict(pi=[256, 256], vf=[256, 256]))"
)
#: Every expression string of the shipped ymls, with the value rl-zoo3's eval gives it (written
#: out by hand: the test must not eval either).
SHIPPED = {
    ZOO_PPO: {
        "log_std_init": -2,
        "ortho_init": False,
        "activation_fn": nn.ReLU,
        "net_arch": {"pi": [256, 256], "vf": [256, 256]},
    },
    # the tuned PPO entries (issue 21): the zoo's string with the study's log_std_init
    ZOO_PPO.replace("log_std_init=-2", "log_std_init=-1.0"): {
        "log_std_init": -1.0,
        "ortho_init": False,
        "activation_fn": nn.ReLU,
        "net_arch": {"pi": [256, 256], "vf": [256, 256]},
    },
    ZOO_PPO.replace("log_std_init=-2", "log_std_init=0.0"): {  # BoxLift-v0's study
        "log_std_init": 0.0,
        "ortho_init": False,
        "activation_fn": nn.ReLU,
        "net_arch": {"pi": [256, 256], "vf": [256, 256]},
    },
    "dict(net_arch=[256, 256])": {"net_arch": [256, 256]},
    "dict(net_arch=[400, 300])": {"net_arch": [400, 300]},
    "dict(info_keywords=('is_success',))": {"info_keywords": ("is_success",)},
    "dict()": {},
    # sac_demo.yml: rl-zoo3's get_class_by_name of the one class a yml may name
    "get_class_by_name('baselines.demo_replay.DemoReplayBuffer')": DemoReplayBuffer,
}


def _payloads(path: str) -> list[str]:
    return [
        f"__import__('os').system('touch {path}') or dict()",
        f"[__import__('os').system('touch {path}')]",
        f"dict(a=open({path!r}, 'w'))",
        f"exec(\"open({path!r}, 'w')\")",
        "().__class__.__bases__[0].__subclasses__()",
        "().__class__",
        "nn.ReLU.__init__.__globals__",
        "nn.Module",
        "th.load",
        f"(lambda: open({path!r}, 'w'))()",
        f"[open({path!r}, 'w') for _ in (1,)]",
        "dict(**globals())",
        "{**{}}",
        "dict(a=1 if True else 2)",
        "dict(a=[1] * 10**9)",
        "dict(net_arch=x)",
        "f'{1}'",
        "__builtins__",
        "get_class_by_name('os.system')",
        "get_class_by_name('baselines.demo_replay.add_demonstrations')",
        "get_class_by_name('baselines.demo_replay.DemoReplayBuffer').__init__.__globals__",
        "get_class_by_name('baselines.demo_replay.DemoReplayBuffer', 'x')",
        "get_class_by_name(name='baselines.demo_replay.DemoReplayBuffer')",
        "get_class_by_name(*['baselines.demo_replay.DemoReplayBuffer'])",
        "get_class_by_name",
    ]


@pytest.mark.parametrize("i", range(len(_payloads("F"))))
def test_code_in_an_expression_is_refused_and_never_runs(i, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    target = tmp_path / "PWNED"
    text = _payloads(str(target))[i]
    with pytest.raises(ValueError) as info:
        parse_expression(text, "ppo.policy_kwargs")
    msg = str(info.value)
    assert msg.startswith("ppo.policy_kwargs: ") and "is not allowed" in msg, msg
    assert "allowed: numbers, strings" in msg and "nn.<ReLU|Tanh" in msg, msg
    assert not target.exists()
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("  dict(\n  a=-1.5e-3,\n  b=(1, 'x'), c=None, d=True, e=+2)\n", {
            "a": -1.5e-3, "b": (1, "x"), "c": None, "d": True, "e": 2}),
        ("{'norm_obs': False, 'norm_reward': True}", {"norm_obs": False, "norm_reward": True}),
        ("dict(optimizer_class=th.optim.Adam, activation_fn=torch.nn.GELU)", {
            "optimizer_class": __import__("torch").optim.Adam, "activation_fn": nn.GELU}),
        ("[nn.Tanh, nn.ELU, nn.LeakyReLU, nn.SiLU]", [nn.Tanh, nn.ELU, nn.LeakyReLU, nn.SiLU]),
        ("True", True),
        ("{(1, 2): -3}", {(1, 2): -3}),
    ],
)  # fmt: skip
def test_literals_dict_calls_and_allowed_names_are_read(text, value):
    assert parse_expression(text, "k") == value


def test_not_an_expression_is_refused_with_the_key():
    for text in ("dict(", "import os", "a = 1", "\0"):
        with pytest.raises(ValueError, match=r"^sac\.replay_buffer_kwargs: .* is not an expr"):
            parse_expression(text, "sac.replay_buffer_kwargs")
    with pytest.raises(ValueError, match=r"nested too deeply|not an expression"):
        parse_expression("[" * 5000 + "]" * 5000, "k")


def test_every_allowed_name_resolves():
    for name in ALLOWED_NAMES:
        assert isinstance(parse_expression(name, "k"), type), name
    for name in ALLOWED_CLASSES:
        assert isinstance(parse_expression(f"get_class_by_name({name!r})", "k"), type), name


def test_yaml_mappings_are_data_with_names_resolved():
    value = {"activation_fn": "nn.Tanh", "net_arch": {"pi": [64], "vf": [64]}, "x": "keep me"}
    assert resolve(value, "ppo.kwargs.policy_kwargs") == {**value, "activation_fn": nn.Tanh}
    assert resolve({"info_keywords": ["is_success"]}, "k") == {"info_keywords": ["is_success"]}
    with pytest.raises(ValueError, match=r"^ppo\.policy_kwargs\.activation_fn: 'nn\.Relu' is not"):
        resolve({"activation_fn": "nn.Relu"}, "ppo.policy_kwargs")


def test_read_expressions_checks_what_each_key_stands_for():
    out = read_expressions({"normalize": "dict(norm_obs=True)", "n_steps": 8}, "ppo.kwargs")
    assert out == {"normalize": {"norm_obs": True}, "n_steps": 8}
    assert read_expressions({"normalize": True}, "k") == {"normalize": True}
    with pytest.raises(ValueError, match=r"^ppo\.kwargs\.policy_kwargs must stand for a mapping"):
        read_expressions({"policy_kwargs": "[1, 2]"}, "ppo.kwargs")
    with pytest.raises(ValueError, match=r"^ppo\.kwargs\.normalize must stand for a bool or a map"):
        read_expressions({"normalize": "'yes'"}, "ppo.kwargs")


def test_every_shipped_entry_reads_to_what_rl_zoo3_evals_it_to():
    files = sorted(glob.glob(os.path.join(HYPERPARAMS_DIR, "*.yml")))
    assert len(files) == 6
    seen = set()
    for path in files:
        algo = os.path.basename(path)[:-4]
        with open(path) as f:
            table = yaml.safe_load(f)
        for env_id in table:
            entry = load_hyperparams(algo, env_id)
            out = read_expressions(entry, f"{algo}.yml[{env_id}]")
            for key in EXPRESSION_KEYS:
                if isinstance(entry.get(key), str):
                    assert entry[key] in SHIPPED, (path, env_id, key, entry[key])
                    assert out[key] == SHIPPED[entry[key]], (path, env_id, key)
                    if key == "replay_buffer_class":
                        assert isinstance(out[key], type)
                    else:
                        assert type(out[key]) is dict
                    seen.add(entry[key])
                elif key in entry:
                    assert out[key] == entry[key]  # normalize: true stays True
            assert {k: v for k, v in out.items() if k not in EXPRESSION_KEYS} == {
                k: v for k, v in entry.items() if k not in EXPRESSION_KEYS
            }
    assert seen == set(SHIPPED)  # the table above is exactly what the files hold
    ppo = read_expressions(load_hyperparams("ppo", "lfd_gym/SitUpJoint-v0"), "ppo")
    assert ppo["policy_kwargs"]["activation_fn"] is nn.ReLU
    assert ppo["monitor_kwargs"] == {"info_keywords": ("is_success",)}
    assert read_expressions(load_hyperparams("ppo", "Hopper-v5"), "ppo")["monitor_kwargs"] == {}


def test_make_model_takes_a_yaml_mapping_and_refuses_code_in_a_yml(tmp_path, monkeypatch):
    from baselines.sb3 import make_model

    monkeypatch.chdir(tmp_path)
    model = make_model(
        "ppo", "lfd_gym/SitUpJoint-v0", seed=0,
        overrides={"n_steps": 16, "batch_size": 16, "normalize": "dict(norm_reward=False)",
                   "policy_kwargs": {"net_arch": [8], "activation_fn": "nn.Tanh"}},
    )  # fmt: skip
    assert model.policy.activation_fn is nn.Tanh and model.policy.net_arch == [8]
    assert model.get_vec_normalize_env().norm_reward is False
    target = tmp_path / "PWNED"
    entry = load_hyperparams("ppo", "lfd_gym/SitUpJoint-v0")
    for key in ("policy_kwargs", "monitor_kwargs", "normalize", "replay_buffer_kwargs"):
        bad = tmp_path / f"bad_{key}.yml"
        payload = f"__import__('os').system('touch {target}') or dict()"
        bad.write_text(yaml.safe_dump({"lfd_gym/SitUpJoint-v0": {**entry, key: payload}}))
        with pytest.raises(ValueError, match=rf"^bad_{key}\.yml\[lfd_gym/SitUpJoint-v0\]\.{key}: "):
            make_model("ppo", "lfd_gym/SitUpJoint-v0", seed=0, hyperparams_path=str(bad))
        with pytest.raises(ValueError, match=rf"^ppo\.kwargs\.{key}: the BoolOp"):
            make_model("ppo", "lfd_gym/SitUpJoint-v0", seed=0, overrides={key: payload})
    assert not target.exists()
