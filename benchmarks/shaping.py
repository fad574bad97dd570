"""Speed and memory of the shaping code, each figure measured side by side in this one run.

Run from the repository root::

    python benchmarks/shaping.py

Prints:

1. ``dtw_distance`` (numba kernel, compiled and warmed up before timing) over
   ``dtaidistance.dtw.distance_fast`` (C, with its default pruning) at lengths 100 and 500:
   time ratio ours / theirs, target <= 1.2;
2. the figures of ``bench_rsst()`` from ``benchmarks/shaping_rsst.py``, if importable;
3. each shaping wrapper's ``step`` time over the unwrapped ``step`` time on ``lfd_gym/SitUp-v0``
   (target for ``pts-lcs`` and ``phase-likelihood``: <= 1.25), or "skipped" if ``lfd_gym`` is
   not importable; ``phase-likelihood`` gets the whole set of supported demonstrations as its
   reference (its model is fitted on all of them), the others the selected one;
4. peak RSS (``resource.getrusage().ru_maxrss``) and traced Python-heap memory (``tracemalloc``)
   after 10 and after 1000 wrapped episodes, and their difference in % (target < 5%), on
   ``lfd_gym/SitUp-v0`` if available, else on a stub env with the same trace shape;
5. the STARHMM (``reward_shaping.starhmm``): EM wall time on two demonstration-sized
   trajectories (two supported ``SitUp-v0`` episodes, or two synthetic ones without ``lfd_gym``)
   with a given and with a chosen number of phases (target <= 5 s), and one online filter step
   (``OnlineFilter.update`` of one sample, and per sample within a step's block; target
   <= 50 us).

Timings are the minimum over repeats (``timeit``) or sums over interleaved rounds, so background
load inflates both sides alike.
"""

from __future__ import annotations

import argparse
import gc
import resource
import sys
import time
import timeit
import tracemalloc
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root
sys.path.insert(1, str(Path(__file__).resolve().parent))  # benchmarks/, for shaping_rsst

import reward_shaping
from lfd_gym._optional import optional_import
from lfd_gym.progress import progress
from reward_shaping.distances import HAVE_NUMBA, dtw_distance

_ENV_ID = "lfd_gym/SitUp-v0"
_SEED = 0
_N_DEMOS = 5  # supported demonstrations to pick the reference from
_N_TIMED_EPISODES = 40  # per side, for the step-time ratio
_MEMORY_EPISODES = (10, 1000)


def bench_dtw() -> None:
    dtai = optional_import("dtaidistance.dtw", extra="bench", feature="the DTW speed comparison")

    print("1. DTW: reward_shaping.dtw_distance vs dtaidistance.dtw.distance_fast")
    print(
        f"   ours: {'numba kernel, compiled + warmed up' if HAVE_NUMBA else 'numpy fallback'};"
        " theirs: C with default pruning; random walks, seed 0; min over 7 repeats"
    )
    rng = np.random.default_rng(_SEED)
    for n in (100, 500):
        x = np.cumsum(rng.normal(size=n))
        y = np.cumsum(rng.normal(size=n))
        ours, theirs = dtw_distance(x, y), dtai.distance_fast(x, y)  # warm-up (and JIT)
        assert abs(ours - theirs) <= 1e-9 * max(1.0, theirs), (ours, theirs)
        number = 2000 if n == 100 else 100
        t_ours = (
            min(timeit.repeat(lambda x=x, y=y: dtw_distance(x, y), number=number, repeat=7))
            / number
        )
        t_theirs = (
            min(timeit.repeat(lambda x=x, y=y: dtai.distance_fast(x, y), number=number, repeat=7))
            / number
        )
        print(
            f"   n={n:4d}: ours {t_ours * 1e6:8.1f} us, dtaidistance {t_theirs * 1e6:8.1f} us, "
            f"ratio ours/theirs = {t_ours / t_theirs:.2f} (target <= 1.2)"
        )


def bench_rsst_figures() -> None:
    print("2. RSST / PTS (benchmarks/shaping_rsst.py)")
    try:
        from shaping_rsst import bench_rsst
    except ImportError as err:
        print(f"   skipped: benchmarks/shaping_rsst.py not importable ({err})")
        return
    for key, value in bench_rsst().items():
        print(f"   {key}: {value}")


def _sit_up():
    """(make_env, reference) for SitUp-v0, or None if lfd_gym is not there yet."""
    try:
        import lfd_gym  # noqa: F401
        from lfd_gym.demos import collect
    except ImportError:
        return None
    demos = collect(_ENV_ID, _N_DEMOS, _SEED, supported=True)
    try:
        reference = demos[reward_shaping.select_reference(demos)]
    except ImportError:  # reward_shaping.pts not written yet: any demo serves for timing
        reference = demos[0]
    return (lambda: gym.make(_ENV_ID)), reference, demos


def _episode_step_time(env: gym.Env, seed: int, actions: list[int]) -> tuple[float, int]:
    """Seconds spent in ``env.step`` over one episode, and the number of steps."""
    env.reset(seed=seed)
    total = 0.0
    for n, action in enumerate(actions, start=1):
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        total += time.perf_counter() - start
        if terminated or truncated:
            return total, n
    return total, len(actions)


class _Timed:
    """Wrap a callable and add up the seconds spent in it."""

    def __init__(self, fn) -> None:
        self.fn = fn
        self.seconds = 0.0

    def __call__(self, *args):
        start = time.perf_counter()
        out = self.fn(*args)
        self.seconds += time.perf_counter() - start
        return out


def bench_step_ratio(sit_up, quiet: bool = False) -> None:
    print(f"3. Wrapper step time / unwrapped step time on {_ENV_ID}")
    if sit_up is None:
        print("   skipped: lfd_gym not available")
        return
    make_env, reference, demos = sit_up
    plain = make_env()
    wrapped = {}
    for name in reward_shaping.SHAPINGS:
        ref = demos if name == "phase-likelihood" else reference
        try:
            wrapped[name] = reward_shaping.make(name, make_env(), reference=ref)
        except ImportError as err:  # reward_shaping.pts not written yet
            print(f"   {name}: skipped ({err})")
    rng = np.random.default_rng(_SEED)
    plan = [
        (int(rng.integers(2**31)), rng.integers(0, 3, size=8).tolist())
        for _ in range(_N_TIMED_EPISODES)
    ]
    for env in (plain, *wrapped.values()):  # warm-up: JIT, caches
        _episode_step_time(env, *plan[0])
    parts = {}
    if "pts-lcs" in wrapped:  # where the PTS-LCS wrapper's time goes
        env = wrapped["pts-lcs"]
        parts = {
            "inner env.step": _Timed(env.env.step),
            "IncrementalPTS.extend": _Timed(env._pts.extend),
            "IncrementalPTS.sequence": _Timed(env._pts.sequence),
        }
        env.env.step = parts["inner env.step"]
        env._pts.extend = parts["IncrementalPTS.extend"]
        env._pts.sequence = parts["IncrementalPTS.sequence"]
    totals = dict.fromkeys(["unwrapped", *wrapped], 0.0)
    steps = 0
    timed = progress(plan, desc="wrapper step ratio", unit="episode", quiet=quiet, leave=False)
    for seed, actions in timed:  # interleaved, so drift hits every side alike
        seconds, n = _episode_step_time(plain, seed, actions)
        totals["unwrapped"] += seconds
        steps += n
        for name, env in wrapped.items():
            totals[name] += _episode_step_time(env, seed, actions)[0]
    base = totals["unwrapped"]
    print(
        f"   unwrapped: {base / steps * 1e3:.2f} ms/step over {steps} steps "
        f"({_N_TIMED_EPISODES} episodes, interleaved)"
    )
    for name in wrapped:
        target = " (target <= 1.25)" if name in ("pts-lcs", "phase-likelihood") else ""
        print(
            f"   {name:16s} {totals[name] / steps * 1e3:7.2f} ms/step, "
            f"ratio {totals[name] / base:.3f}{target}"
        )
    if parts:
        rest = totals["pts-lcs"] - sum(t.seconds for t in parts.values())
        breakdown = ", ".join(f"{k} {t.seconds / steps * 1e3:.2f} ms" for k, t in parts.items())
        print(
            f"   pts-lcs per step: {breakdown}; the rest of the wrapper (trace checks, buffer, "
            f"LCS, shaping) {rest / steps * 1e3:.3f} ms"
        )


class _StubSitUp(gym.Env):
    """SitUp-shaped trace without physics: 11 channels, 120 samples per step, 2 steps."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (11,), np.float64)
    action_space = gym.spaces.Discrete(3)
    sensor_names = tuple(f"channel_{i}" for i in range(11))
    sensor_dt = 0.005

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t = 0
        return np.zeros(11), {"sensor_trace": np.zeros((1, 11)), "is_success": False}

    def step(self, action):
        self._t += 1
        t = (self._t - 1) * 120 + np.arange(1, 121)[:, None] * 0.005
        trace = np.sin(t * (1.0 + np.arange(11)) + action) + 0.01 * self.np_random.normal(
            size=(120, 11)
        )
        end = self._t == 2
        return trace[-1], float(end), end, False, {"sensor_trace": trace, "is_success": end}


def bench_memory(sit_up) -> None:
    if sit_up is not None:
        make_env, reference, _ = sit_up
        where = _ENV_ID
    else:
        make_env = _StubSitUp
        reference = np.sin(np.linspace(0, 1.2, 241)[:, None] * (1.0 + np.arange(11)))
        where = "a stub env (lfd_gym not available)"
    name = "pts-lcs"
    try:
        env = reward_shaping.make(name, make_env(), reference=reference)
    except ImportError:
        name = "time-warping"
        env = reward_shaping.make(name, make_env(), reference=reference)
    print(f"4. Memory of '{name}'-wrapped episodes on {where}")
    rng = np.random.default_rng(_SEED)
    figures = {}
    tracemalloc.start()
    done = 0
    for target in _MEMORY_EPISODES:
        while done < target:
            env.reset(seed=int(rng.integers(2**31)))
            finished = False
            while not finished:
                _, _, terminated, truncated, _ = env.step(int(rng.integers(3)))
                finished = terminated or truncated
            done += 1
        gc.collect()
        traced, _ = tracemalloc.get_traced_memory()
        figures[target] = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, traced)
    tracemalloc.stop()
    (rss_a, heap_a), (rss_b, heap_b) = figures[_MEMORY_EPISODES[0]], figures[_MEMORY_EPISODES[1]]
    a, b = _MEMORY_EPISODES
    print(
        f"   peak RSS after {a} episodes: {rss_a / 1024:.1f} MiB, after {b}: "
        f"{rss_b / 1024:.1f} MiB, difference {100 * (rss_b - rss_a) / rss_a:+.2f}% "
        "(target < 5%)"
    )
    print(
        f"   traced heap after {a} episodes: {heap_a / 1024:.1f} KiB, after {b}: "
        f"{heap_b / 1024:.1f} KiB, difference {(heap_b - heap_a) / 1024:+.1f} KiB "
        f"({100 * (heap_b - heap_a) / max(heap_a, 1):+.2f}%)"
    )
    print(f"   trace buffer capacity: {env._buffer.capacity} samples of {env.n_channels} channels")


def bench_starhmm(sit_up) -> None:
    from reward_shaping.starhmm import STARHMM

    if sit_up is not None:
        demos = sit_up[2]
        trajectories = [d.full_trace for d in list(demos)[:2]]
        where = f"two supported {_ENV_ID} episodes"
    else:
        rng = np.random.default_rng(_SEED)
        trajectories = [np.cumsum(rng.normal(size=(261, 11)), axis=0) for _ in range(2)]
        where = "two synthetic random walks (lfd_gym not available)"
    shapes = ", ".join(str(t.shape) for t in trajectories)
    print(f"5. STARHMM on {where} ({shapes})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the warm-up stops EM early on purpose
        STARHMM(3, seed=_SEED, max_iter=2).fit(trajectories)  # imports, JIT
    for n_phases in (3, None):
        start = time.perf_counter()
        model = STARHMM(n_phases, seed=_SEED).fit(trajectories)
        seconds = time.perf_counter() - start
        print(
            f"   EM, n_phases={n_phases}: {seconds:.2f} s wall (kappa {model.n_phases_}, "
            f"{model.n_iter_} iterations, converged {model.converged_}) (target <= 5 s)"
        )
    filt = model.online()
    trace = trajectories[0]
    filt.update(trace[:2])
    sample = trace[2:3]
    number = 2000
    one = min(timeit.repeat(lambda: filt.update(sample), number=number, repeat=5)) / number
    block = trace[3:123]
    per = min(timeit.repeat(lambda: filt.update(block), number=50, repeat=5)) / 50 / len(block)
    print(
        f"   online filter step (kappa {model.n_phases_}, {trace.shape[1]} channels): "
        f"{one * 1e6:.1f} us per update() of one sample, {per * 1e6:.2f} us per sample in a "
        f"block of {len(block)} (target <= 50 us)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    bench_dtw()
    bench_rsst_figures()
    sit_up = _sit_up()
    bench_step_ratio(sit_up, args.quiet)
    bench_memory(sit_up)
    bench_starhmm(sit_up)


if __name__ == "__main__":
    main()
