"""Every env reproduces a reference rollout recorded before the step-speed work.

Per case below, a rollout of 30 steps (8 for the keyframe ids ``SitUp-v0`` and ``Walk-v0``,
whose steps are whole keyframe moves of 0.2-0.4 s and episodes 4-6 steps long, so that the
files stay small) with a fixed reset seed, fixed random actions from ``action_space.seed(0)``
and a reset with the next seed whenever an episode ends: the observations, rewards,
terminated/truncated flags, every numeric ``info`` entry and every ``info["sensor_trace"]``
(reset traces included). The speed-ups of issue 9 (``benchmarks/env_step.py``) and everything
since must not change the v0 ids' behaviour.

Two kinds of reference, so that a new machine cannot fail by rounding and a behaviour change
cannot pass:

- **Tolerance references** (:data:`TOLERANCE_REFERENCES`, full arrays; the original made by
  main's code at commit b4ebb18): every case is compared with each of them within
  ``RTOL``/``ATOL`` on every machine and under every version, integer and boolean arrays
  (episode ends, trace lengths, info keys) exactly. Rounding moves these rollouts by at most
  6.6e-10 (MuJoCo 4.1.0), 5.1e-11 (``X86_V3`` against ``X86_V4``) and 1.7e-11 (an AVX-512 machine
  with ``AVX512_ICL``), a 1e-12 relative change of gravity by at most 1e-9, while a real
  behaviour change moves them by far more (:func:`test_the_tolerance_catches_a_behaviour_change`:
  gravity changed by 0.1 % moves every case beyond the tolerance; MuJoCo 4.2.0 moves the supported
  sit-up's observation by 0.02 and fails).
- **Exact references** (:data:`EXACT_REFERENCES`): the SHA-256 of every array, per *numerics
  fingerprint* (``baselines.results.numerics_fingerprint``: the versions of MuJoCo, NumPy,
  SciPy, Gymnasium and Python, the C library, NumPy's enabled dispatch targets and CPU features,
  the BLAS kernel). Where the running fingerprint has one, every array must match it bit for
  bit; elsewhere the test warns, naming the fields in which the fingerprint differs from the
  nearest recorded one. Exactness is demanded only where it is known to hold: the NumPy SIMD
  level alone (the rule until this change) was not enough, two ``X86_V4`` machines that differ
  in ``AVX512_ICL`` differ by 1.7e-11.

:func:`test_the_reference_holds_on_a_second_dispatch_path` runs the whole check again in a process
whose NumPy has its AVX-512 targets (elsewhere its other dispatch targets) disabled with
``NPY_DISABLE_CPU_FEATURES``: another set of kernels on the same machine, as a new machine would
have. Record a machine's exact references, under the lock, with::

    PYTHONPATH=$PWD python tests/envs/test_step_reference.py --record
    NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR" PYTHONPATH=$PWD \
        python tests/envs/test_step_reference.py --record

(it refuses when a rollout is beyond the tolerance of the tolerance references: that is a
behaviour change, which for a v0 id is a bug and otherwise a new version).

Info entries added after the tolerance references (``ADDED_INFO``: ``task_progress``, issue 21)
are left out of the comparison, not written into the files.

Every trace is padded to ``max_trace_samples`` rows with its length in
``info["sensor_trace_len"]``; the rollout keeps the valid rows (``valid_trace``), which are the
traces the references hold, and leaves ``sensor_trace_len`` out of the numeric entries (it is
``trace_rows``). The padding itself is checked here too: zeros after the valid rows.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401  (registers the ids)
from baselines.results import fingerprint_digest, numerics_fingerprint
from lfd_gym.wrappers import valid_trace

#: The tolerance references: full arrays of every case, compared within ``RTOL``/``ATOL``
#: everywhere. ``step_reference.npz`` is the original (b4ebb18; its machine was not recorded:
#: an ``X86_V4`` one by its rounding signature). ``step_reference_x86_v3.npz`` was written on an
#: ``X86_V3`` machine (AMD EPYC) under the lock after checking that it agrees with the original
#: within the tolerance. Both are one behaviour (:func:`test_the_tolerance_references_agree`).
#: ``step_reference_v1.npz`` holds the v1 ids' cases (written by ``--add-cases`` under the lock
#: when the v1 ids were registered: they have no older reference).
TOLERANCE_REFERENCES = ("step_reference.npz", "step_reference_x86_v3.npz", "step_reference_v1.npz")
#: The exact references: per numerics fingerprint (``baselines.results.numerics_fingerprint``,
#: keyed by its digest) the SHA-256 of every array of every case, recorded by ``--record`` on a
#: machine of that fingerprint after its rollouts passed the tolerance check.
EXACT_REFERENCES = "step_reference_exact.json"
DATA = os.path.join(os.path.dirname(__file__), "data")
FINGERPRINT = numerics_fingerprint()
DIGEST = fingerprint_digest(FINGERPRINT)
SEED = 7
#: Float tolerance where no exact reference holds: ``|got - expected| <= ATOL + RTOL * |expected|``.
RTOL, ATOL = 1e-6, 1e-8
#: NumPy's dispatch targets that run AVX-512 kernels (``NPY_DISABLE_CPU_FEATURES`` takes them).
AVX512_TARGETS = ("X86_V4", "AVX512_SKX", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL", "AVX512_SPR")

#: (case name, env id, kwargs, steps): every id, and the supported condition (teacher forces,
#: the per-sample hook) of the humanoid ids.
CASES: tuple[tuple[str, str, dict[str, Any], int], ...] = (
    ("SitUp", "lfd_gym/SitUp-v0", {}, 8),
    ("SitUp_supported", "lfd_gym/SitUp-v0", {"supported": True}, 8),
    ("SitUpJoint", "lfd_gym/SitUpJoint-v0", {}, 30),
    ("SitUpJoint_supported", "lfd_gym/SitUpJoint-v0", {"supported": True}, 30),
    ("Walk", "lfd_gym/Walk-v0", {}, 8),
    ("Walk_supported", "lfd_gym/Walk-v0", {"supported": True}, 8),
    ("WalkJoint", "lfd_gym/WalkJoint-v0", {}, 30),
    ("WalkJoint_supported", "lfd_gym/WalkJoint-v0", {"supported": True}, 30),
    ("AppleReach", "lfd_gym/AppleReach-v0", {}, 30),
    ("BoxLift", "lfd_gym/BoxLift-v0", {}, 30),
    ("WalkJoint_v1", "lfd_gym/WalkJoint-v1", {}, 30),
    ("AppleReach_v1", "lfd_gym/AppleReach-v1", {}, 30),
    ("BoxLift_v1", "lfd_gym/BoxLift-v1", {}, 30),
)


#: Info entries added after the fixtures were made, which they therefore do not hold (an added
#: readout, no change of the existing ones; each has its own tests): ``task_progress`` (issue
#: 21, tests/envs/test_task_progress.py). Any other new entry fails the comparison.
ADDED_INFO = ("task_progress",)


def _numbers(info: dict[str, Any]) -> dict[str, float]:
    """The numeric (bool, int, float) entries of an info dict (``sensor_trace_len`` and
    :data:`ADDED_INFO` aside)."""
    return {
        k: float(v)
        for k, v in info.items()
        if isinstance(v, bool | int | float | np.bool_ | np.integer | np.floating)
        and k != "sensor_trace_len"
        and k not in ADDED_INFO
    }


def _trace(env: gym.Env, info: dict[str, Any]) -> np.ndarray:
    """The valid rows of ``info["sensor_trace"]``, after checking the padding around them."""
    trace = info["sensor_trace"]
    assert trace.shape == (env.unwrapped.max_trace_samples, len(env.unwrapped.sensor_names))
    rows = valid_trace(info)
    assert (trace[len(rows) :] == 0.0).all()  # zeros, which compare equal (data_equivalence)
    return rows


def rollout(env_id: str, kwargs: dict[str, Any], n_steps: int) -> dict[str, np.ndarray]:
    """The arrays of one case: ``n_steps`` steps, resets where an episode ends."""
    env = gym.make(env_id, **kwargs)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    seed = SEED
    obs, info = env.reset(seed=seed)
    observations, traces, rows = [obs], [_trace(env, info)], [_numbers(info)]
    rewards, flags = [], []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        observations.append(obs)
        traces.append(_trace(env, info))
        rows.append(_numbers(info))
        rewards.append(reward)
        flags.append((terminated, truncated))
        if terminated or truncated:
            seed += 1
            obs, info = env.reset(seed=seed)
            observations.append(obs)
            traces.append(_trace(env, info))
            rows.append(_numbers(info))
    env.close()
    keys = sorted({k for r in rows for k in r})
    return {
        "obs": np.array(observations),
        "rewards": np.array(rewards),
        "flags": np.array(flags),
        "trace": np.concatenate(traces),
        "trace_rows": np.array([len(t) for t in traces]),
        "info_keys": np.array(keys),
        "info": np.array([[r.get(k, np.nan) for k in keys] for r in rows]),
    }


def _load(name: str) -> dict[str, np.ndarray]:
    with np.load(os.path.join(DATA, name)) as f:
        return dict(f)


def load_exact() -> dict[str, Any]:
    """The exact references: ``{digest: {"fingerprint": ..., "cases": {case: {key: sha}}}}``."""
    path = os.path.join(DATA, EXACT_REFERENCES)
    if not os.path.exists(path):
        return {}
    with open(path, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="module")
def references() -> list[dict[str, np.ndarray]]:
    return [_load(name) for name in TOLERANCE_REFERENCES]


def case_arrays(reference: dict[str, np.ndarray], name: str) -> dict[str, np.ndarray]:
    """A case's arrays in a reference file (keys ``"<case>/<array>"``), by array name."""
    return {k.split("/", 1)[1]: v for k, v in reference.items() if k.startswith(f"{name}/")}


def first_holding(references: list[dict[str, np.ndarray]], name: str) -> dict[str, np.ndarray]:
    """The case's arrays in the first tolerance reference that holds it."""
    for reference in references:
        if any(k.startswith(f"{name}/") for k in reference):
            return case_arrays(reference, name)
    raise KeyError(f"no tolerance reference holds the case {name} (run --add-cases)")


def array_digest(value: np.ndarray) -> str:
    """SHA-256 of an array's dtype, shape and bytes (equal digests: equal bits)."""
    value = np.ascontiguousarray(value)
    h = hashlib.sha256(f"{value.dtype.str}{value.shape}".encode())
    h.update(value.tobytes())
    return h.hexdigest()


def exact_differences(name: str, got: dict[str, np.ndarray], hashes: dict[str, str]) -> list[str]:
    """The arrays of a case whose bits differ from an exact reference's digests."""
    if set(got) != set(hashes):
        return [f"{name}: arrays {sorted(got)} instead of {sorted(hashes)}"]
    return [
        f"{name}/{k} differs in its bits" for k, v in got.items() if array_digest(v) != hashes[k]
    ]


def tolerance_differences(
    name: str, got: dict[str, np.ndarray], reference: dict[str, np.ndarray]
) -> list[str]:
    """What differs between a case's rollout and a tolerance reference (empty: they agree).

    Floats within ``RTOL``/``ATOL``, every other dtype (episode ends, trace lengths, info keys)
    exactly.
    """
    keys = set(case_arrays(reference, name))
    if set(got) != keys:
        return [f"{name}: arrays {sorted(got)} instead of {sorted(keys)}"]
    out = []
    for key, value in got.items():
        expected = reference[f"{name}/{key}"]
        if value.shape != expected.shape or value.dtype != expected.dtype:
            out.append(
                f"{name}/{key}: {value.dtype}{value.shape}, expected {expected.dtype}"
                f"{expected.shape}"
            )
        elif value.dtype.kind != "f":
            if not np.array_equal(value, expected):
                out.append(f"{name}/{key} differs")
        elif not np.allclose(value, expected, rtol=RTOL, atol=ATOL, equal_nan=True):
            finite = np.isfinite(expected) & np.isfinite(value)
            err = np.abs(value - expected)[finite].max(initial=0.0)
            out.append(f"{name}/{key}: largest difference {err:.3g} beyond the tolerance")
    return out


def fingerprint_mismatch(exact: dict[str, Any]) -> str:
    """Why no exact reference holds here: the fields in which the running fingerprint differs
    from the nearest recorded one ("" when one is recorded for it)."""
    if DIGEST in exact:
        return ""
    if not exact:
        return "no exact reference is recorded"
    recorded = [e["fingerprint"] for e in exact.values()]
    nearest = min(recorded, key=lambda f: sum(f.get(k) != v for k, v in FINGERPRINT.items()))
    fields = [k for k, v in FINGERPRINT.items() if nearest.get(k) != v]
    return (
        f"numerics fingerprint {DIGEST} has no exact reference (nearest recorded one differs in "
        f"{', '.join(fields)})"
    )


def check_case(
    name: str,
    got: dict[str, np.ndarray],
    references: list[dict[str, np.ndarray]],
    exact: dict[str, Any],
) -> tuple[bool, list[str]]:
    """``(exact, failures)`` of one case: within the tolerance of every tolerance reference
    that holds it, and bit for bit where the running fingerprint has an exact reference."""
    failures = [
        f"{ref_name}: {d}"
        for ref_name, ref in zip(TOLERANCE_REFERENCES, references, strict=True)
        if any(k.startswith(f"{name}/") for k in ref)
        for d in tolerance_differences(name, got, ref)
    ]
    hashes = exact.get(DIGEST, {}).get("cases", {}).get(name)
    if hashes is not None:
        failures += [
            f"{EXACT_REFERENCES}[{DIGEST}]: {d}" for d in exact_differences(name, got, hashes)
        ]
    return hashes is not None, failures


@pytest.mark.parametrize(("name", "env_id", "kwargs", "n_steps"), CASES, ids=[c[0] for c in CASES])
def test_rollout_reproduces_the_reference(name, env_id, kwargs, n_steps, references):
    """Bit for bit where an exact reference holds this fingerprint, within the tolerance always."""
    exact = load_exact()
    is_exact, failures = check_case(name, rollout(env_id, kwargs, n_steps), references, exact)
    assert not failures, (
        f"behaviour change ({'bit for bit' if is_exact else 'beyond rounding'}): {failures}"
    )
    if not is_exact:
        warnings.warn(
            f"{fingerprint_mismatch(exact) or f'{name} has no exact reference'}: the reference "
            f"rollouts are checked within rtol={RTOL}, atol={ATOL} only; under the lock "
            "(pip install -c constraints.txt ...) record this machine's with python "
            "tests/envs/test_step_reference.py --record",
            stacklevel=1,
        )


def second_dispatch_path() -> str | None:
    """A ``NPY_DISABLE_CPU_FEATURES`` value that puts NumPy on another dispatch path here: the
    AVX-512 targets where it runs them, else the rest of its enabled targets (None: no target
    to disable)."""
    enabled = FINGERPRINT["numpy_dispatch"]
    avx512 = [t for t in enabled if t in AVX512_TARGETS]
    return " ".join(avx512 or enabled) or None


def test_the_reference_holds_on_a_second_dispatch_path():
    """The same check in a process whose NumPy runs other kernels (its AVX-512 groups off):
    a new machine's rounding is this kind of difference, and it must pass here too."""
    disable = second_dispatch_path()
    if disable is None:  # pragma: no cover - a NumPy with nothing dispatched
        pytest.skip("NumPy dispatches to no CPU target on this machine: no second path")
    already = os.environ.get("NPY_DISABLE_CPU_FEATURES", "")
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": f"{already} {disable}".strip()}
    run = subprocess.run(
        [sys.executable, __file__, "--check"], env=env, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stdout + run.stderr
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert report["fingerprint"]["numpy_dispatch"] != FINGERPRINT["numpy_dispatch"], report
    assert report["cases"] == [c[0] for c in CASES]
    assert not report["failures"]
    if report["digest"] in load_exact():
        assert report["exact"] == report["cases"]


def test_the_tolerance_references_agree(references):
    """The tolerance references are one behaviour: only float rounding tells them apart, on
    every case two of them hold; and every case has one."""
    for name, *_ in CASES:
        holding = [r for r in references if case_arrays(r, name)]
        assert holding, f"no tolerance reference holds {name}"
        first, *rest = holding
        for other in rest:
            assert not tolerance_differences(name, case_arrays(other, name), first)


def test_every_exact_reference_is_of_the_tolerance_references_cases(references):
    """Each recorded fingerprint holds digests of the arrays the tolerance references hold."""
    exact = load_exact()
    assert exact, f"{EXACT_REFERENCES} records no machine"
    for digest, entry in exact.items():
        assert fingerprint_digest(entry["fingerprint"]) == digest
        assert set(entry["cases"]) == {c[0] for c in CASES}
        for name, hashes in entry["cases"].items():
            assert set(hashes) == set(first_holding(references, name)), name


def test_the_exact_check_catches_one_ulp(references):
    """One float moved by one ulp fails the exact check and passes the tolerance one."""
    name = "AppleReach"
    got = {k: v.copy() for k, v in case_arrays(references[0], name).items()}
    hashes = {k: array_digest(v) for k, v in got.items()}
    assert not exact_differences(name, got, hashes)
    got["obs"][3, 2] = np.nextafter(got["obs"][3, 2], np.inf)
    assert exact_differences(name, got, hashes) == [f"{name}/obs differs in its bits"]
    assert not tolerance_differences(name, got, references[0])


def test_the_fingerprint_names_what_moves_the_bits():
    """Each factor known to move the bits changes the digest, so no such machine matches."""
    base = numerics_fingerprint()
    assert base == FINGERPRINT  # stable within a process
    for key, value in base.items():
        changed = {**base, key: {**value, "numpy": "0"} if isinstance(value, dict) else ["x"]}
        assert fingerprint_digest(changed) != DIGEST, key
    assert {"numpy_dispatch", "cpu_features", "blas", "libc", "versions"} <= set(base)
    assert {"mujoco", "numpy"} <= set(base["versions"])


@pytest.mark.slow
def test_the_tolerance_catches_a_behaviour_change(references, monkeypatch):
    """Gravity changed by 0.1 % is a behaviour change the float tolerance must report, per case."""
    make = gym.make

    def perturbed(*args: Any, **kwargs: Any) -> gym.Env:
        env = make(*args, **kwargs)
        env.unwrapped.model.opt.gravity *= 1.001
        return env

    monkeypatch.setattr(gym, "make", perturbed)
    for name, env_id, kwargs, n_steps in CASES:
        expected = {f"{name}/{k}": v for k, v in first_holding(references, name).items()}
        assert tolerance_differences(name, rollout(env_id, kwargs, n_steps), expected), name


def test_reference_rollouts_are_not_trivial(references):
    """The fixture exercises what it should: traces, rewards that move, an episode end."""
    arrays = {name: first_holding(references, name) for name, *_ in CASES}
    for name, _, _, n_steps in CASES:
        assert arrays[name]["rewards"].shape == (n_steps,)
        assert arrays[name]["trace"].shape[0] > n_steps
        assert np.isfinite(arrays[name]["trace"]).all()
        assert np.unique(arrays[name]["rewards"]).size > 1
    ended = [n for n, *_ in CASES if arrays[n]["flags"].any()]
    assert ended, "no case reaches an episode end (the reset-after-end path is untested)"


def _check() -> int:
    """``--check``: every case's check in this process; prints one JSON line, exit 1 on failure."""
    references = [_load(name) for name in TOLERANCE_REFERENCES]
    exact = load_exact()
    report: dict[str, Any] = {
        "digest": DIGEST, "fingerprint": FINGERPRINT, "cases": [], "exact": [], "failures": []
    }  # fmt: skip
    for name, env_id, kwargs, n_steps in CASES:
        is_exact, failures = check_case(name, rollout(env_id, kwargs, n_steps), references, exact)
        report["cases"].append(name)
        report["exact"] += [name] if is_exact else []
        report["failures"] += failures
    print(json.dumps(report))
    return 1 if report["failures"] else 0


def _record() -> int:
    """``--record``: this fingerprint's exact reference, after the tolerance check passes."""
    references = [_load(name) for name in TOLERANCE_REFERENCES]
    cases: dict[str, dict[str, str]] = {}
    for name, env_id, kwargs, n_steps in CASES:
        got = rollout(env_id, kwargs, n_steps)
        first_holding(references, name)  # KeyError: a case without a tolerance reference
        _, failures = check_case(name, got, references, {})
        if failures:
            print(f"not recorded, a behaviour change beyond rounding: {failures}", file=sys.stderr)
            return 1
        cases[name] = {k: array_digest(v) for k, v in got.items()}
    exact = load_exact()
    exact[DIGEST] = {"fingerprint": FINGERPRINT, "cases": cases}
    with open(os.path.join(DATA, EXACT_REFERENCES), "w", encoding="utf-8") as f:
        json.dump(exact, f, indent=1, sort_keys=True)
        f.write("\n")
    print(f"recorded {DIGEST} in {EXACT_REFERENCES} ({len(exact)} fingerprints)")
    return 0


def _add_cases(name: str) -> int:
    """``--add-cases NAME.npz``: the full arrays of the cases no tolerance reference holds yet
    (a newly registered id's), written to ``data/NAME.npz``; then list it in
    :data:`TOLERANCE_REFERENCES` and ``--record``."""
    path = os.path.join(DATA, name)
    existing = [_load(n) for n in TOLERANCE_REFERENCES if os.path.exists(os.path.join(DATA, n))]
    new = [c for c in CASES if not any(case_arrays(r, c[0]) for r in existing)]
    if not new or os.path.exists(path):
        print(f"nothing written: {'every case has a reference' if not new else path + ' exists'}")
        return 1
    arrays = {
        f"{case}/{key}": value
        for case, env_id, kwargs, n_steps in new
        for key, value in rollout(env_id, kwargs, n_steps).items()
    }
    np.savez_compressed(path, **arrays)
    print(f"wrote {path}: {', '.join(c[0] for c in new)}")
    return 0


if __name__ == "__main__":
    commands = {"--check": _check, "--record": _record}
    if len(sys.argv) == 3 and sys.argv[1] == "--add-cases":
        raise SystemExit(_add_cases(sys.argv[2]))
    if len(sys.argv) != 2 or sys.argv[1] not in commands:
        raise SystemExit(
            "usage: python tests/envs/test_step_reference.py --check | --record | "
            "--add-cases NAME.npz"
        )
    raise SystemExit(commands[sys.argv[1]]())
