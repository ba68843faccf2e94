"""Links of the README and the docs pages: every relative link and image names a file of the repository.

Fast (no mkdocs build): the Markdown is scanned, not rendered. Generated files under
``results/`` count when they exist. The docs site itself (``make docs``, ``make docs-check``)
is checked by mkdocs ``--strict`` and by ``docs/check_site.py`` in headless Chromium.
"""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]

_FENCE = re.compile(r"^\s*(```|~~~)")
_INLINE_CODE = re.compile(r"(`+)(?:(?!\1).)+?\1")
_MD_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$")
_HTML_REF = re.compile(r"""\b(?:src|href)=["']([^"']+)["']""")
_EXTERNAL = re.compile(r"^(?:[a-z][a-z0-9+.-]*:|//)", re.IGNORECASE)  # http:, https:, mailto:, data:, ...
_FORBIDDEN = re.compile(r"(?:^|/)spec/|(?:^|/)shared(?:/|$)")


def links(path: Path) -> list[tuple[int, str]]:
    """(line number, target) of every Markdown / HTML link and image outside code."""
    found, fenced = [], False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        line = _INLINE_CODE.sub("", line)
        for pattern in (_MD_LINK, _REF_DEF, _HTML_REF):
            found.extend((number, m.group(1)) for m in pattern.finditer(line))
    return found


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def test_pages_exist():
    names = {_rel(p) for p in PAGES}
    for page in ("docs/index.md", "docs/leaderboard.md", "docs/papers/nav_risk.md", "docs/papers/quad_gru_a3c.md",
                 "docs/papers/attitude.md", "docs/papers/roadmap.md", "docs/envs/dynamic_obstacle_nav.md",
                 "docs/envs/quad_depth_avoid.md", "docs/envs/gravity_from_image.md", "docs/papers/exploration.md",
                 "docs/envs/explore_rooms.md"):
        assert page in names, f"{page} is missing"


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_relative_links_resolve_inside_the_repository(page: Path):
    broken = []
    for number, target in links(page):
        if _EXTERNAL.match(target) or target.startswith("#"):
            continue
        path_part = unquote(target.split("#", 1)[0].split("?", 1)[0])
        if not path_part:
            continue
        resolved = (ROOT / path_part.lstrip("/")) if path_part.startswith("/") else (page.parent / path_part)
        resolved = resolved.resolve()
        if not resolved.is_relative_to(ROOT):
            broken.append(f"{_rel(page)}:{number}: link {target!r} points outside the repository")
        elif not resolved.exists():
            broken.append(f"{_rel(page)}:{number}: link {target!r} names {_rel(resolved)}, which does not exist")
    assert not broken, "\n".join(broken)


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_no_links_to_specs_or_shared(page: Path):
    bad = [f"{_rel(page)}:{number}: link {target!r} points at the specs or ../shared, outside the repository"
           for number, target in links(page) if _FORBIDDEN.search(target) and not _EXTERNAL.match(target)]
    assert not bad, "\n".join(bad)


def test_link_scanner_sees_links_images_and_skips_code(tmp_path: Path):
    page = tmp_path / "page.md"
    page.write_text("a [x](one.md) and ![y](img/two.png \"t\")\n"
                    "`[not](code.md)` <img src=\"three.gif\">\n"
                    "```\n[fenced](four.md)\n```\n"
                    "[ref]: five.md\n", encoding="utf-8")
    assert [t for _, t in links(page)] == ["one.md", "img/two.png", "three.gif", "five.md"]
    assert _FORBIDDEN.search("../../shared/spec/nav_risk.md")
    assert _FORBIDDEN.search("spec/attitude.md")
    assert not _FORBIDDEN.search("papers/attitude.md")


ENV_PAGES = {"DynamicObstacleNav-v0": "dynamic_obstacle_nav", "QuadDepthAvoid-v1": "quad_depth_avoid",
             "GravityFromImage-v0": "gravity_from_image", "ExploreRooms-v0": "explore_rooms"}


@pytest.mark.parametrize("env_id", sorted(ENV_PAGES))
def test_env_page_shows_a_config_table_with_every_key(env_id):
    """The page's config table is generated from describe() of the config the env really uses."""
    import dataclasses

    import gymnasium as gym

    import navzoo  # noqa: F401

    env = gym.make(env_id)
    try:
        config_cls = type(env.unwrapped.config)
    finally:
        env.close()
    page = (DOCS / "envs" / f"{ENV_PAGES[env_id]}.md").read_text()
    marker = re.search(r"<!-- config: ([\w.]+):(\w+) -->", page)
    assert marker and marker.group(2) == config_cls.__name__, f"{env_id}'s page has no config table of {config_cls}"
    import importlib

    from navzoo.core.config import describe

    assert getattr(importlib.import_module(marker.group(1)), marker.group(2)) is config_cls
    table = describe(config_cls)  # what docs/hooks.py puts in place of the marker
    missing = [f.name for f in dataclasses.fields(config_cls) if f"`{f.name}`" not in table]
    assert not missing, f"{env_id}'s config table lacks {missing}"


def test_every_env_id_has_a_preview_under_one_megabyte():
    """The README's env table shows one preview per current id, made by docs/gen_media.py."""
    import navzoo

    previews = {p.stem: p for p in (DOCS / "assets" / "envs").glob("*.gif")}
    assert set(previews) == set(navzoo.NAVZOO_IDS)
    for env_id, path in previews.items():
        assert 0 < path.stat().st_size < 2**20, f"{path.name} is {path.stat().st_size} bytes"
        assert f"docs/assets/envs/{env_id}.gif" in (ROOT / "README.md").read_text()
