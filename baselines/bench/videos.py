"""Rollout videos for the leaderboard site: one episode of a policy, rendered headless to MP4.

``record_episode(env_id, policy, path, seed=...)`` plays one episode of ``policy(obs, info)`` in
``gym.make(env_id, render_mode="rgb_array", width=..., height=...)`` and writes it as H.264 MP4
(``yuv420p``, ``+faststart``: what every browser plays) through imageio-ffmpeg's
``write_frames``. Set ``MUJOCO_GL=egl`` (or ``osmesa``) on a machine without a display.

What is hand-written here, and why: the frame clock. A keyframe id's step is 0.4-0.7 s of
physics (``SitUp-v0`` has two steps), so one frame per ``env.step`` would give a three-frame
film. The envs expose no per-sample callback (and their sample loops are kept free of one for
speed, ``benchmarks/env_step.py``), so while an episode is filmed :class:`_FrameTap` wraps
``mujoco.mj_step`` and calls ``env.render()`` each time the simulated clock passes the next
frame time; outside :func:`record_episode` nothing is patched and nothing costs anything.
Physics, observations and rewards are those of the bare env (the tap only reads the state).

Playback speed: the video of an episode of up to ``T`` simulated seconds lasts
``clip(T, min_seconds, max_seconds)`` seconds, so a 1.3 s sit-up plays in slow motion
(``speed`` < 1) and a 40 s box lift fast (``speed`` > 1); the page prints the speed.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

__all__ = ["Video", "playback_speed", "record_episode"]

Policy = Callable[[Any, dict[str, Any]], Any]

#: frames per second of the written videos
DEFAULT_FPS = 20
#: the H.264 constant rate factor (0 best, 51 worst)
_CRF = 30
#: shadow map size (texels) of the filming context: the models ask for 4096, which costs a
#: software renderer (EGL on a machine without a GPU) ~0.3 s a frame at 320 x 240; 1024 and no
#: floor reflections cost ~0.1 s and look the same at that size
_SHADOW_SIZE = 1024


@dataclass(frozen=True)
class Video:
    """One written rollout video.

    Attributes
    ----------
    path : str
        The MP4 file.
    frames : int
        Frames written.
    fps : int
        Frames per second of playback.
    speed : float
        Simulated seconds per second of playback (< 1: slow motion).
    sim_seconds : float
        Simulated time of the episode filmed (s).
    steps : int
        Env steps of the episode.
    success : bool
        ``info["is_success"]`` at the episode's last step.
    episode_return : float
        Sum of the env's rewards over the episode (unshaped).
    size_bytes : int
        Size of the file.
    """

    path: str
    frames: int
    fps: int
    speed: float
    sim_seconds: float
    steps: int
    success: bool
    episode_return: float
    size_bytes: int

    @property
    def seconds(self) -> float:
        """Playback length (s)."""
        return self.frames / self.fps


def playback_speed(episode_seconds: float, min_seconds: float, max_seconds: float) -> float:
    """Simulated seconds per playback second for an episode of ``episode_seconds`` at most.

    The video lasts ``clip(episode_seconds, min_seconds, max_seconds)``; ``min_seconds`` above
    ``max_seconds`` counts as ``max_seconds``.

    Raises
    ------
    ValueError
        If a duration is not positive.
    """
    for name, v in (("episode_seconds", episode_seconds), ("max_seconds", max_seconds)):
        if not v > 0:
            raise ValueError(f"{name} must be a positive number of seconds, got {v!r}")
    if not min_seconds >= 0:
        raise ValueError(f"min_seconds must be a number of seconds >= 0, got {min_seconds!r}")
    playback = min(max(episode_seconds, min(min_seconds, max_seconds)), max_seconds)
    return episode_seconds / playback


class _FrameTap:
    """Renders ``env`` every ``frame_dt`` simulated seconds from inside its physics steps."""

    def __init__(self, env: gym.Env, frame_dt: float, sink: Callable[[np.ndarray], None]) -> None:
        self._env = env
        self._data = env.unwrapped.data
        self._frame_dt = frame_dt
        self._sink = sink
        self._next = 0.0
        self._busy = False
        self.frames = 0

    def frame(self) -> None:
        """Render the current state as the frame of every frame time it has reached.

        A physics call longer than a frame period gives that many copies of its last state,
        so playback keeps the simulated clock's pace.
        """
        self._busy = True
        try:
            image = np.ascontiguousarray(self._env.render())
        finally:
            self._busy = False
        now = float(self._data.time)
        while True:
            self._sink(image)
            self.frames += 1
            self._next += self._frame_dt
            if now < self._next - 1e-9:
                break

    def start(self) -> None:
        """The first frame (the reset state); frame times count from here."""
        self._next = float(self._data.time)
        self.frame()

    def _after_step(self, d: Any) -> None:
        if d is self._data and not self._busy and float(d.time) >= self._next - 1e-9:
            self.frame()

    @contextmanager
    def tapped(self) -> Iterator[None]:
        original = mujoco.mj_step

        def mj_step(m: Any, d: Any, nstep: int = 1) -> None:
            original(m, d, nstep)
            self._after_step(d)

        mujoco.mj_step = mj_step
        try:
            yield
        finally:
            mujoco.mj_step = original


def _episode_seconds(env: gym.Env) -> float:
    """The longest episode of ``env`` in simulated seconds (time limit x dt, lead-in added)."""
    steps = env.spec.max_episode_steps if env.spec is not None else None
    if not steps:
        name = env.spec.id if env.spec else env
        raise ValueError(f"{name}: no max_episode_steps to size a video by")
    unwrapped = env.unwrapped
    return steps * float(unwrapped.dt) + float(getattr(unwrapped, "lead_in", 0.0))


def record_episode(
    env_id: str,
    policy: Policy | Callable[[gym.Env], Policy],
    path: str,
    *,
    seed: int,
    env_kwargs: dict[str, Any] | None = None,
    width: int = 320,
    height: int = 240,
    fps: int = DEFAULT_FPS,
    min_seconds: float = 4.0,
    max_seconds: float = 15.0,
    policy_needs_env: bool = False,
) -> Video:
    """Film one episode of ``policy`` on ``env_id`` from reset seed ``seed`` into ``path``.

    Parameters
    ----------
    env_id : str
        A registered id.
    policy : callable
        ``policy(obs, info) -> action``; with ``policy_needs_env=True`` a factory
        ``policy(env) -> policy`` (the teacher's ``teaching_action`` lives on the env).
    path : str
        The MP4 file to write (its directory is made).
    seed : int
        ``env.reset(seed=seed)``.
    env_kwargs : dict, optional
        ``gym.make`` kwargs (``supported=True`` for the teacher's demonstration).
    width, height : int
        Frame size in pixels; multiples of 16 (H.264 macro blocks), at least 16.
    fps : int
        Playback frames per second.
    min_seconds, max_seconds : float
        Bounds of the playback length (see :func:`playback_speed`).
    policy_needs_env : bool
        ``policy`` is a factory taking the env.

    Returns
    -------
    Video

    Raises
    ------
    ValueError
        On a frame size that is not a positive multiple of 16, or a non-positive ``fps``.
    ImportError
        Without imageio-ffmpeg (``pip install 'lfd-gym[site]'``).
    """
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, int) or v < 16 or v % 16:
            raise ValueError(f"{name} must be a positive multiple of 16 pixels, got {v!r}")
    if not isinstance(fps, int) or fps < 1:
        raise ValueError(f"fps must be a positive int, got {fps!r}")
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ImportError("videos need imageio-ffmpeg: pip install 'lfd-gym[site]'") from None
    import lfd_gym  # noqa: F401

    kwargs = env_kwargs or {}
    env = gym.make(env_id, render_mode="rgb_array", width=width, height=height, **kwargs)
    env.unwrapped.model.vis.quality.shadowsize = _SHADOW_SIZE  # read when the context is made
    act = policy(env) if policy_needs_env else policy
    speed = playback_speed(_episode_seconds(env), min_seconds, max_seconds)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    writer = imageio_ffmpeg.write_frames(
        path,
        (width, height),
        fps=fps,
        codec="libx264",
        pix_fmt_out="yuv420p",
        quality=None,
        output_params=["-crf", str(_CRF), "-preset", "slow", "-movflags", "+faststart", "-an"],
    )
    writer.send(None)
    tap = _FrameTap(env, speed / fps, writer.send)
    steps, total, success = 0, 0.0, False
    try:
        obs, info = env.reset(seed=seed)
        env.render()  # makes the viewer, whose scene flags are then set
        env.unwrapped.mujoco_renderer.viewer.scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        t0 = float(env.unwrapped.data.time)
        tap.start()
        with tap.tapped():
            done = False
            while not done:
                obs, reward, terminated, truncated, info = env.step(act(obs, info))
                steps += 1
                total += float(reward)
                done = terminated or truncated
        success = bool(info.get("is_success", False))
        sim_seconds = float(env.unwrapped.data.time) - t0
    finally:
        writer.close()
        env.close()
    return Video(
        path=path,
        frames=tap.frames,
        fps=fps,
        speed=speed,
        sim_seconds=sim_seconds,
        steps=steps,
        success=success,
        episode_return=total,
        size_bytes=os.path.getsize(path),
    )
