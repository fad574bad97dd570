"""The documentation site: built with warnings as errors, every internal link resolves, one
generated page per registered task with its frame, and the pages in headless Chromium."""

from __future__ import annotations

import re
from pathlib import Path

import gymnasium as gym
import pytest

import lfd_gym
from baselines.bench.cli import main
from baselines.bench.docs import (
    SOURCE,
    _join_wrapped_rows,
    broken_links,
    build_docs,
    env_ids,
    env_page,
    slug,
)
from baselines.bench.site_cards import CARDS, PAPERS, env_facts
from tests.baselines.test_bench_site import _artefact_dir, _chromium, needs_chromium

# Sphinx 9 and myst-parser announce their Sphinx 11 API changes on every page
pytestmark = [
    pytest.mark.filterwarnings("ignore::PendingDeprecationWarning:sphinx"),
    pytest.mark.filterwarnings("ignore::PendingDeprecationWarning:myst_parser"),
]


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The site, built once for this module (about a minute on 2 cores)."""
    out = tmp_path_factory.mktemp("docs") / "site"
    meta = build_docs(out, quiet=True)  # DocsError on any warning or broken link
    print(f"docs build: {meta['pages']} pages, {meta['wall_time_s']:.1f} s")
    return meta


def test_the_registry_gives_the_task_pages() -> None:
    assert env_ids() == list(lfd_gym.REGISTERED_IDS)
    assert slug("lfd_gym/SitUp-v0") == "SitUp-v0"


def test_a_table_row_wrapped_in_a_docstring_is_joined() -> None:
    text = "| a | b |\n|---|---|\n| 1 | one, wrapped\nonto two lines |\n\nprose\nmore prose"
    assert _join_wrapped_rows(text).splitlines() == [
        "| a | b |",
        "|---|---|",
        "| 1 | one, wrapped onto two lines |",
        "",
        "prose",
        "more prose",
    ]


def test_an_env_page_is_made_of_the_docstring_card_and_registry() -> None:
    env_id = "lfd_gym/BoxLift-v0"
    facts = env_facts(env_id)
    page = env_page(env_id, facts, "frame.png")
    card = CARDS[env_id]
    spec = gym.spec(env_id)
    assert page.startswith("# BoxLift-v0\n")
    assert "![lfd_gym/BoxLift-v0 after reset(seed=0)](frame.png)" in page
    for heading in ("Action Space", "Observation Space", "Rewards", "Version History"):
        assert f"\n## {heading}\n" in page
    assert "\n## Episode End and success test\n" in page
    assert "{py:class}`lfd_gym.envs.box_lift.BoxLiftEnv`" in page
    assert f"`{facts['observation_space']}`" in page and f"`{facts['action_space']}`" in page
    assert f"at most {spec.max_episode_steps} steps" in page
    assert all(f"`{t}`" in page for t in facts["reward_terms"])
    assert " ".join(card.supported.split()) in page
    assert PAPERS[card.paper][0] in page
    assert f"`{spec.entry_point}`" in page and f"`{spec.vector_entry_point}`" in page
    # the observation table's row that the docstring wraps is one row on the page
    assert "capped at 0.1) |" in page
    assert not re.search(r"^at 0\.1\) \|", page, flags=re.M)


def test_broken_links_finds_a_missing_file(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "a.html").write_text(
        '<a href="sub/b.html#x">b</a> <a href="https://example.org/">out</a> '
        '<a href="#top">top</a> <img src="missing.png"> <a href="sub/">dir</a>'
    )
    (tmp_path / "sub" / "b.html").write_text('<a href="../a.html?q=1">a</a>')
    assert broken_links(tmp_path) == [("a.html", "missing.png"), ("a.html", "sub/")]
    (tmp_path / "sub" / "index.html").write_text("")
    (tmp_path / "missing.png").write_bytes(b"")
    assert broken_links(tmp_path) == []


def test_cli_docs_without_sources_says_where_they_are(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["docs", "--out", str(tmp_path / "out"), "--source", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "no docs sources at" in err and "a checkout of lfd-gym" in err
    assert (SOURCE / "conf.py").is_file()  # this checkout has them


@pytest.mark.slow
def test_docs_build_has_no_warnings_and_no_broken_links(site: dict) -> None:
    assert site["warnings"] == ""  # built with -W: a warning would have raised DocsError
    out = Path(site["out"])
    assert broken_links(out) == []
    n_links = sum(
        len(re.findall(r'(?:href|src)="(?![a-z]+:|#)', p.read_text())) for p in out.rglob("*.html")
    )
    assert n_links > 500  # the check above had links to check


@pytest.mark.slow
def test_one_page_and_one_frame_per_registered_task(site: dict) -> None:
    out = Path(site["out"])
    index = (out / "envs" / "index.html").read_text()
    for env_id in env_ids():
        page = out / "envs" / f"{slug(env_id)}.html"
        html = page.read_text()
        assert f'href="{slug(env_id)}.html"' in index
        assert gym.spec(env_id).entry_point in html
        frames = re.findall(r'<img alt="[^"]*" src="(\.\./_images/[^"]+\.png)"', html)
        assert len(frames) == 1, frames
        frame = (page.parent / frames[0]).resolve()
        assert frame.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and frame.stat().st_size > 10_000


@pytest.mark.slow
def test_api_reference_covers_the_packages_and_links_env_classes_to_their_pages(
    site: dict,
) -> None:
    api = Path(site["out"]) / "api"
    for page, module in [
        ("lfd_gym", "lfd_gym.demos"),
        ("lfd_gym.envs", "lfd_gym.envs.sit_up"),
        ("reward_shaping", "reward_shaping.wrappers"),
        ("baselines", "baselines.qlearning"),
        ("baselines.bench", "baselines.bench.config"),
    ]:
        assert f'id="module-{module}"' in (api / f"{page}.html").read_text(), module
    envs = (api / "lfd_gym.envs.html").read_text()
    assert 'id="lfd_gym.envs.sit_up.SitUpEnv"' in envs
    assert 'href="../envs/SitUp-v0.html"' in envs
    assert "## Description" not in envs  # the manual is on the task page, not read as rST


@pytest.mark.slow
@needs_chromium
def test_docs_in_a_real_browser(site: dict, tmp_path: Path) -> None:
    """The index and a task page open from the file system in headless Chromium: no console
    errors, and every image (the task's frame) decodes."""
    from selenium.webdriver.support.ui import WebDriverWait

    out = Path(site["out"])
    driver = _chromium()
    try:
        for page, n_images in ((out / "index.html", 0), (out / "envs" / "SitUp-v0.html", 1)):
            driver.get(page.as_uri())
            WebDriverWait(driver, 30).until(
                lambda d: d.execute_script("return document.readyState") == "complete"
            )
            images = driver.execute_script(
                "return Array.from(document.images)"
                ".map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])"
            )
            frames = [i for i in images if i[0].startswith("../_images/")]
            assert len(frames) == n_images, images
            assert all(done and width > 0 for _, done, width in images), images
            severe = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
            assert not severe, (page, severe)
        shot = tmp_path / "docs_env_page.png"
        assert driver.save_screenshot(str(shot))
        artefacts = _artefact_dir()
        artefacts.mkdir(parents=True, exist_ok=True)
        (artefacts / shot.name).write_bytes(shot.read_bytes())
    finally:
        driver.quit()
