"""``lfd-bench site``: table, best row, env cards, videos, and the page in a real browser."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import lfd_gym
from baselines.bench.site import best_row, best_seed, build_site, render_table
from baselines.bench.site_cards import CARDS, docstring_sections, env_facts
from baselines.bench.videos import playback_speed, record_episode
from baselines.results import versions

ROOT = Path(__file__).resolve().parents[2]
QUICK = ROOT / "results" / "quick"
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


def _table() -> pd.DataFrame:
    base = {
        "task": "T",
        "seeds": 5,
        "return": 0.0,
        "auc": 0.5,
        "first_success": 2,
        "steps_to_first_success": 10.0,
        "iqm_low": 0.1,
        "iqm_high": 0.9,
    }
    rows = [
        {"learner": "random", "shaping": "none", "iqm": 0.9, "success_rate": 0.9},
        {"learner": "ppo", "shaping": "none", "iqm": 0.4, "success_rate": 0.6},
        {"learner": "ppo", "shaping": "pts-lcs [potential]", "iqm": 0.6, "success_rate": 0.5},
        {"learner": "dqn", "shaping": "none", "iqm": 0.6, "success_rate": 0.7},
    ]
    return pd.DataFrame([{**base, **r} for r in rows])


def test_best_row_is_highest_iqm_then_success_and_never_random() -> None:
    best = best_row(_table(), "T")
    # random has the highest IQM but is the floor; ppo/pts-lcs and dqn tie on IQM, dqn has
    # the higher success rate
    assert (best.learner, best.shaping) == ("dqn", "none")
    assert best_row(_table(), "other") is None


def test_best_seed_is_best_final_success_then_return_then_lowest() -> None:
    rows = []
    for seed, final_sr, final_ret in [(0, 0.5, 3.0), (1, 1.0, 1.0), (2, 1.0, 2.0), (3, 1.0, 2.0)]:
        rows += [
            ("T", "q", "none", seed, 0, 1.0, 9.0),
            ("T", "q", "none", seed, 10, final_sr, final_ret),
        ]
    curves = pd.DataFrame(
        rows, columns=["task", "learner", "shaping", "seed", "step", "success_rate", "return"]
    )
    assert best_seed(curves, "T", "q", "none") == 2  # step 0 values are ignored
    with pytest.raises(ValueError, match="no learning curve"):
        best_seed(curves, "T", "q", "pts-lcs [paper]")


def test_render_table_carries_values_and_cis() -> None:
    t = _table().assign(
        poi=[np.nan, np.nan, 0.75, np.nan], poi_low=0.5, poi_high=1.0, poi_episodes=np.nan
    )
    out = render_table(t, best_index=3, table_id="table-T")
    assert out.count("<tr") == 1 + len(t)
    assert 'data-column="poi"' in out
    assert "poi_episodes" not in out  # a Q-learning-only column without values is left out
    assert "0.75 [0.50, 1.00]" in out
    assert "0.60 [0.10, 0.90]" in out  # IQM with its CI
    assert "10 (2/5)" in out  # steps to first success with k/n
    assert out.count("★") == 1 and '<tr class="best"><td data-sort="dqn">' in out
    assert re.findall(r'data-sort="([^"]*)">0\.60 \[', out) == [repr(0.6), repr(0.6)]


def test_playback_speed() -> None:
    assert playback_speed(1.3, 4.0, 15.0) == pytest.approx(1.3 / 4.0)  # slow motion
    assert playback_speed(40.0, 4.0, 15.0) == pytest.approx(40.0 / 15.0)
    assert playback_speed(10.0, 4.0, 15.0) == 1.0
    assert playback_speed(10.0, 4.0, 2.0) == pytest.approx(5.0)  # min above max: max wins
    with pytest.raises(ValueError, match="max_seconds"):
        playback_speed(1.0, 0.0, 0.0)


def test_every_task_has_a_card_and_its_reproductions_exist() -> None:
    assert set(CARDS) == set(lfd_gym.REGISTERED_IDS)
    for task, card in CARDS.items():
        for rep in card.reproductions:
            assert (ROOT / "results" / rep.path).is_file(), (task, rep.path)


def test_env_facts_come_from_the_env() -> None:
    facts = env_facts("lfd_gym/SitUp-v0")
    assert facts["action_space"] == "Discrete(3)"
    assert facts["max_episode_steps"] == 2
    assert facts["reward_terms"] == ["reward_goal"]
    assert facts["teacher"] is True
    assert len(facts["sensor_names"]) == 11
    assert "is_success" in facts["episode_end"] and "reward_goal" in facts["rewards"]
    sections = docstring_sections(type("X", (), {"__doc__": "a\n\n## One\nx\n\n## Two\ny z\n"}))
    assert sections == {"One": "x", "Two": "y z"}


def test_reproduction_tables_keep_a_norm_in_a_cell(tmp_path: Path) -> None:
    from baselines.bench.site import _markdown

    path = tmp_path / "t.md"
    path.write_text("# T\n\n| demo | |p(N)-g| mm | total |\n|---|---|---|\n| A | 4.5 | -65 |\n")
    out = _markdown(str(path))
    assert out.count("<th>") == 3 and "<th>|p(N)-g| mm</th>" in out
    assert out.count("<td>") == 3


def test_build_site_refuses_a_folder_that_is_not_a_report(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="results_dir must be a folder written by"):
        build_site(str(tmp_path), str(tmp_path / "site"), videos=False, quiet=True)


def test_site_without_videos(tmp_path: Path) -> None:
    out = tmp_path / "site"
    meta = build_site(str(QUICK), str(out), videos=False, quiet=True, command="test")
    page = (out / "index.html").read_text()
    table = pd.read_csv(QUICK / "leaderboard.csv")
    tables = re.findall(r'<table class="sortable".*?</table>', page)
    assert len(tables) == table.task.nunique()
    assert sum(t.count("<tr") - 1 for t in tables) == len(table)  # one a row, plus the header
    for png in QUICK.glob("*.png"):
        assert (out / "figures" / png.name).is_file()
        assert f'src="figures/{png.name}"' in page
    assert "Table IV" in page and "<table>" in page  # the reproduction, rendered from Markdown
    assert "Videos not built" in page and not (out / "videos").exists()
    saved = json.loads((out / "meta.json").read_text())
    assert saved["command"] == "test" and saved["size_bytes"] == meta["size_bytes"] > 0
    assert "$" not in page.replace("$\\tau$", "")  # every template field filled


def test_site_says_when_the_results_were_made_with_other_versions(tmp_path: Path) -> None:
    src = tmp_path / "quick"
    shutil.copytree(QUICK, src)
    meta = json.loads((src / "meta.json").read_text())
    out = tmp_path / "site"
    # made with the running versions (and SIMD level) of whatever machine runs this: no note
    (src / "meta.json").write_text(json.dumps({**meta, "versions": versions()}))
    built = build_site(str(src), str(out), videos=False, quiet=True, command="test")
    assert built["versions_differ"] == []
    assert "Versions differ" not in (out / "index.html").read_text()
    # the committed meta of another machine's SIMD level is named as such
    other = "X86_V3" if versions()["numpy_simd"] != "X86_V3" else "X86_V4"
    (src / "meta.json").write_text(
        json.dumps({**meta, "versions": {**versions(), "numpy_simd": other}})
    )
    built = build_site(str(src), str(out), videos=False, quiet=True, command="test")
    assert built["versions_differ"] == [f"numpy_simd {other} -> {versions()['numpy_simd']}"]
    meta.pop("versions", None)
    meta["mujoco"] = "3.1.0"
    (src / "meta.json").write_text(json.dumps(meta))
    built = build_site(str(src), str(out), videos=False, quiet=True, command="test")
    page = (out / "index.html").read_text()
    assert "Versions differ" in page and "mujoco 3.1.0 -&gt; " in page
    assert built["versions_differ"][0].startswith("mujoco 3.1.0 -> ")


@pytest.mark.slow
def test_record_episode_frame_clock(tmp_path: Path) -> None:
    path = tmp_path / "v.mp4"
    video = record_episode(
        "lfd_gym/SitUp-v0",
        lambda obs, info: 1,
        str(path),
        seed=0,
        width=64,
        height=48,
        fps=10,
        min_seconds=2.6,
        max_seconds=5.0,
    )
    # 1.3 s of simulated time shown in 2.6 s: half speed, one frame per 0.05 s simulated,
    # plus the reset frame
    assert video.speed == pytest.approx(0.5)
    assert video.sim_seconds == pytest.approx(1.3)
    assert video.frames == round(1.3 / 0.05) + 1
    assert video.steps == 2 and video.size_bytes == path.stat().st_size > 0
    import imageio_ffmpeg

    n_frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert n_frames == video.frames and seconds == pytest.approx(video.seconds, abs=0.15)
    with pytest.raises(ValueError, match="width must be a positive multiple of 16"):
        record_episode("lfd_gym/SitUp-v0", lambda o, i: 1, str(path), seed=0, width=50)


@pytest.mark.slow
def test_filming_leaves_the_physics_alone(tmp_path: Path) -> None:
    """The frame tap renders from inside the physics steps: the episode must be the bare env's."""
    import gymnasium as gym

    actions = np.random.default_rng(0).uniform(-1, 1, size=(60, 9)).astype(np.float32)

    def policy(obs: np.ndarray, info: dict) -> np.ndarray:
        policy.k += 1
        return actions[policy.k - 1]

    policy.k = 0
    import mujoco

    original = mujoco.mj_step
    video = record_episode(
        "lfd_gym/SitUpJoint-v0",
        policy,
        str(tmp_path / "j.mp4"),
        seed=5,
        width=64,
        height=48,
        fps=10,
        min_seconds=1.0,
        max_seconds=1.0,
    )
    env = gym.make("lfd_gym/SitUpJoint-v0")
    env.reset(seed=5)
    total = sum(float(env.step(a)[1]) for a in actions)
    assert video.steps == 60 and video.frames > 5
    assert video.episode_return == total
    assert mujoco.mj_step is original  # the tap is gone after the episode


@pytest.mark.slow
def test_run_cell_keeps_the_policy_it_evaluated() -> None:
    import gymnasium as gym

    from baselines.bench.cells import evaluate, run_cell
    from baselines.bench.config import expand, load_config

    config = load_config(
        {"experiment": "t", "tasks": [{"id": "lfd_gym/SitUp-v0"}], "shapings": [{"name": "none"}],
         "learners": [{"name": "qlearning", "steps": 20}], "seeds": [3],
         "evaluation": {"episodes": 2, "points": 1}}
    )  # fmt: skip
    (cell,) = expand(config)
    kept = run_cell({"cell": cell, "reference": None, "keep_policy": True})
    assert kept["status"] == "done", kept.get("traceback")
    # the kept policy is the trained one: it scores the row's final evaluation again
    env = gym.make(cell.task)
    seeds = [cell.eval_seed + i for i in range(cell.eval_episodes)]
    m = kept["metrics"]
    final = (m["success_rate"], m["return"], m["progress"])
    assert evaluate(env, kept["policy"], seeds) == final == tuple(kept["curve"][-1][1:])


def _one_task_report(tmp_path: Path, task: str) -> Path:
    """``results/quick`` cut down to ``task`` (one best cell to re-run, three videos)."""
    src = tmp_path / "report"
    src.mkdir()
    for name in ("leaderboard.csv", "curves.csv", "skipped.csv"):
        df = pd.read_csv(QUICK / name)
        df[df.task == task].to_csv(src / name, index=False)
    pngs = [p.name for p in QUICK.glob(f"{task.split('/')[-1]}_*.png")]
    for name in ("meta.json", "leaderboard.md", *pngs):
        shutil.copyfile(QUICK / name, src / name)
    return src


def _artefact_dir() -> Path:
    return Path(os.environ.get("LFD_BENCH_ARTIFACTS", ROOT / ".lfd-bench" / "artifacts"))


needs_chromium = pytest.mark.skipif(
    not (os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)),
    reason=f"no Chromium binary ({CHROMIUM}, {CHROMEDRIVER}): apt-get install -y chromium "
    "chromium-driver (.ci/run installs them)",
)


def _chromium():
    """Headless Chromium (the distribution's binary) through Selenium, console logs kept."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--window-size=1440,900",
        "--autoplay-policy=no-user-gesture-required",
    ):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def _media_loaded(driver, wait) -> tuple[list, list]:
    """Wait for the page; assert every image decoded and every video has a positive duration.

    Returns the images ``[src, complete, naturalWidth]`` and the video durations (s)."""
    wait.until(lambda d: d.execute_script("return document.readyState") == "complete")
    images = driver.execute_script(
        "return Array.from(document.images).map(i => [i.src, i.complete, i.naturalWidth])"
    )
    assert all(done and width > 0 for _, done, width in images), images
    # every video reaches loadedmetadata (readyState >= 1) with a positive duration
    ready = "return Array.from(document.querySelectorAll('video')).every(v => v.readyState > 0)"
    wait.until(lambda d: d.execute_script(ready))
    durations = driver.execute_script(
        "return Array.from(document.querySelectorAll('video')).map(v => v.duration)"
    )
    assert all(d > 0 and math.isfinite(d) for d in durations), durations
    return images, durations


def _screenshot(driver, tmp_path: Path, name: str, max_height: int = 8000) -> None:
    """A screenshot of the whole page, kept as a test artefact (``_artefact_dir()``)."""
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(1440, min(int(height) + 140, max_height))
    driver.execute_script("window.scrollTo(0, 0)")
    shot = tmp_path / name
    assert driver.save_screenshot(str(shot))
    artefacts = _artefact_dir()
    artefacts.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(shot, artefacts / name)
    assert (artefacts / name).stat().st_size > 10_000


@pytest.mark.slow
@needs_chromium
def test_site_in_a_real_browser(tmp_path: Path) -> None:
    """The page in headless Chromium: no console errors, every image and video loads, a
    click on a column header sorts the table, and a screenshot of the index is saved."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    report = _one_task_report(tmp_path, "lfd_gym/SitUp-v0")
    out = tmp_path / "site"
    meta = build_site(
        str(report),
        str(out),
        max_video_seconds=1.0,
        reproductions=str(ROOT / "results"),
        quiet=True,
        command="test",
    )
    films = [e for v in meta["videos"].values() for e in v if e.get("file")]
    assert meta["tasks"] == ["lfd_gym/SitUp-v0"] and len(films) == 3  # teacher, random, best
    assert all(e["reproduced"] for e in films if e["kind"] == "best")

    driver = _chromium()
    try:
        driver.get((out / "index.html").as_uri())
        wait = WebDriverWait(driver, 30)
        images, durations = _media_loaded(driver, wait)
        assert len(images) == len(list(report.glob("*.png"))) == 3
        assert len(durations) == len(films)

        table = driver.find_element(By.ID, "table-SitUp-v0")
        header = table.find_element(By.CSS_SELECTOR, 'th[data-column="train_episodes"] button')
        col = driver.execute_script(
            "return Array.from(arguments[0].tHead.rows[0].cells)"
            ".findIndex(c => c.dataset.column === 'train_episodes')",
            table,
        )

        def column() -> list[float]:
            return [
                float(x)
                for x in driver.execute_script(
                    "return Array.from(arguments[0].tBodies[0].rows)"
                    ".map(r => r.cells[arguments[1]].dataset.sort)",
                    table,
                    col,
                )
            ]

        before = column()
        header.click()
        ascending = column()
        header.click()
        descending = column()
        assert before != sorted(before)  # the click had something to do
        assert ascending == sorted(before) and descending == sorted(before, reverse=True)
        assert sorted(before) != sorted(before, reverse=True)

        severe = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert not severe, severe
        _screenshot(driver, tmp_path, "index.png")
    finally:
        driver.quit()


@needs_chromium
def test_committed_site_in_a_real_browser(tmp_path: Path) -> None:
    """``results/site`` (the committed leaderboard's site) opens from the file system: one
    table per task, every figure and video of its folders loads, no console errors."""
    from selenium.webdriver.support.ui import WebDriverWait

    site = ROOT / "results" / "site"
    meta = json.loads((site / "meta.json").read_text())
    assert meta["command"].startswith("lfd-bench site results/leaderboard")
    driver = _chromium()
    try:
        driver.get((site / "index.html").as_uri())
        images, durations = _media_loaded(driver, WebDriverWait(driver, 60))
        assert sorted(Path(src).name for src, _, _ in images) == sorted(
            p.name for p in (site / "figures").glob("*.png")
        )
        assert (
            len(durations) == len(list((site / "videos").glob("*.mp4"))) >= 2 * len(meta["tasks"])
        )
        tables = driver.execute_script(
            "return Array.from(document.querySelectorAll('table[id^=\"table-\"]')).length"
        )
        assert tables == len(meta["tasks"]) == 6
        severe = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert not severe, severe
        _screenshot(driver, tmp_path, "committed_site.png", max_height=16000)
    finally:
        driver.quit()


def test_rerun_best_finds_a_demo_started_row_by_its_label() -> None:
    """The site films the best row's seed again; a PI² row's label names its start
    (``pi2 [init demo]``), and the re-run finds that cell, not none or both starts."""
    from baselines.bench.site import rerun_best

    config = {
        "experiment": "t", "tasks": [{"id": "lfd_gym/SitUpJoint-v0"}],
        "shapings": [{"name": "none"}],
        "learners": [{"name": "pi2", "steps": 60, "kwargs": {"init": "demo"}},
                     {"name": "pi2", "steps": 60, "kwargs": {"init": "zero"}}],
        "seeds": 1, "evaluation": {"episodes": 1, "points": 1}, "reference": {"n_demos": 2},
    }  # fmt: skip
    row = rerun_best(config, "lfd_gym/SitUpJoint-v0", "pi2 [init demo]", "none", 0)
    assert row["status"] == "done" and row["cell"].learner_kwargs["init"] == "demo"
    with pytest.raises(ValueError, match=r"0 cells .* pi2 \[init one\]"):
        rerun_best(config, "lfd_gym/SitUpJoint-v0", "pi2 [init one]", "none", 0)
