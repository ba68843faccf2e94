"""mkdocs hooks of the navzoo docs site (``hooks: [docs/hooks.py]`` in mkdocs.yml).

Generated content is pulled in at build time, so the site never holds a stale copy:

* ``results/`` (repository root, written by ``navzoo leaderboard`` and the paper tables) is
  served under ``results/`` of the site: its Markdown files become pages, its images are
  copied. Nothing under ``docs/`` duplicates it.
* Markers in a page (HTML comments, so a page reads fine on GitHub too) are replaced:

  ``<!-- config: navzoo.envs.nav2d:NavConfig -->``
      the config table, ``navzoo.core.config.describe(NavConfig)``.
  ``<!-- docstring: navzoo.envs.nav2d.env:DynamicObstacleNavEnv level=3 -->``
      the object's docstring, headings moved to ``level``.
  ``<!-- levels: navzoo.envs.quad.levels:LEVELS -->``
      a ``{level: dataclass}`` mapping as a table, one row per field.
  ``<!-- include: results/tables/nav_risk.md level=3 -->``
      a file of the repository, headings moved to ``level``; its relative links and images
      are re-targeted to where the page lives (or written as code when the target is not
      part of the site). A missing file gives a note while ``results/`` does not exist yet,
      and a warning (a ``--strict`` failure) once it does, unless the marker says ``pending=yes``
      (a table whose long run has not been committed yet: the note, and no warning).
  ``<!-- tables: results/tables -->``
      every ``*.md`` in that folder, each under a heading of its name.
  ``<!-- plots: nav_* quad_* -->``
      every image under ``results/`` whose name matches a pattern and that the page does
      not show yet (``*`` for all).
  ``<!-- experiments: nav_risk -->``
      the canonical presets ``navzoo/zoo_configs/experiment/<paper>/*.yaml`` as a table.
* Docstrings rendered by mkdocstrings name the method specs (``spec/<paper>.md``), which
  are not part of the repository; those names become links to the paper pages.
"""

from __future__ import annotations

import fnmatch
import importlib
import inspect
import logging
import os
import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.navzoo")

ROOT = Path(__file__).resolve().parents[1]
#: the generated results; NAVZOO_DOCS_RESULTS points the build at another copy (a throwaway one for tests)
RESULTS = Path(os.environ.get("NAVZOO_DOCS_RESULTS") or ROOT / "results").resolve()
PRESETS = ROOT / "navzoo" / "zoo_configs" / "experiment"
IMAGE_SUFFIXES = {".png", ".svg", ".jpg", ".jpeg", ".gif", ".webp"}
SERVED_SUFFIXES = IMAGE_SUFFIXES | {".md"}
#: spec page name -> the docs page that describes that paper
SPEC_PAGES = {
    "nav_risk": "papers/nav_risk.md",
    "quad_gru_a3c": "papers/quad_gru_a3c.md",
    "attitude": "papers/attitude.md",
    "phd_slam": "papers/phd_slam.md",
    "exploration": "papers/exploration.md",
}

_MARKER = re.compile(r"^[ \t]*<!--\s*(config|docstring|levels|include|tables|plots|experiments):\s*(.*?)\s*-->[ \t]*$",
                     re.MULTILINE)
_MD_LINK = re.compile(r"(!?)\[((?:[^\[\]]|\[[^\]]*\])*)\]\(\s*<?([^)\s>]+)>?((?:\s+\"[^\"]*\")?)\s*\)")
_HTML_REF = re.compile(r"""(\b(?:src|href)=)(["'])([^"']+)\2""")
_FENCE = re.compile(r"^\s*(```|~~~)")
_HEADING = re.compile(r"^(#{1,6})(\s)")
_SPEC_NAMES = "|".join(SPEC_PAGES)
_SPEC_HTML = re.compile(rf"(?:<code>)?(?:\.\./)*(?:shared/)?spec/({_SPEC_NAMES})\.md(?:</code>)?")
_SPEC_MD = re.compile(rf"`{{1,2}}(?:\.\./)*(?:shared/)?spec/({_SPEC_NAMES})\.md`{{1,2}}|"
                      rf"(?<![\w/`])(?:\.\./)*(?:shared/)?spec/({_SPEC_NAMES})\.md")


# ---------------------------------------------------------------- files


def on_files(files: Files, config) -> Files:
    """Serve ``results/**`` (Markdown and images) under ``results/`` of the site."""
    if RESULTS.is_dir():
        for path in sorted(RESULTS.rglob("*")):
            if not path.is_file() or path.suffix.lower() not in SERVED_SUFFIXES:
                continue
            if any(part.startswith(".") for part in path.relative_to(RESULTS).parts):
                continue
            uri = _results_uri(path)
            if files.get_file_from_path(uri) is None:
                files.append(File.generated(config, uri, abs_src_path=str(path)))
    return files


def _results_uri(path: Path) -> str:
    return "results/" + path.resolve().relative_to(RESULTS).as_posix()


def _repo_path(rel: str) -> Path:
    """A path written as from the repository root; ``results/...`` means the results folder in use."""
    head, _, rest = rel.partition("/")
    return (RESULTS / rest) if head == "results" else ROOT / rel


def _show(path: Path) -> str:
    path = path.resolve()
    if path.is_relative_to(RESULTS):
        return _results_uri(path)
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else str(path)


# ---------------------------------------------------------------- markers


def _args(text: str) -> tuple[list[str], dict[str, str]]:
    words, options = [], {}
    for word in text.split():
        key, sep, value = word.partition("=")
        if sep and key.isidentifier():
            options[key] = value
        else:
            words.append(word)
    return words, options


def _import(target: str):
    module, _, name = target.partition(":")
    obj = importlib.import_module(module)
    for part in filter(None, name.split(".")):
        obj = getattr(obj, part)
    return obj


def _outside_fences(lines: list[str]):
    fenced = False
    for i, line in enumerate(lines):
        if _FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield i, line


def _shift_headings(markdown: str, level: int) -> str:
    """Move the headings of ``markdown`` so that its highest one is at ``level``."""
    lines = markdown.splitlines()
    found = [len(m.group(1)) for _, line in _outside_fences(lines) if (m := _HEADING.match(line))]
    if not found:
        return markdown
    shift = level - min(found)
    for i, line in list(_outside_fences(lines)):
        m = _HEADING.match(line)
        if m:
            lines[i] = "#" * max(1, min(6, len(m.group(1)) + shift)) + line[len(m.group(1)):]
    return "\n".join(lines)


def _served_uri(path: Path, docs_dir: Path) -> str | None:
    """The site URI of a repository file when the site serves it, else None."""
    path = path.resolve()
    if not path.is_file():
        return None
    if path.is_relative_to(docs_dir):
        return path.relative_to(docs_dir).as_posix()
    if path.is_relative_to(RESULTS) and path.suffix.lower() in SERVED_SUFFIXES:
        return _results_uri(path)
    return None


def _resolve(target: str, source_dir: Path) -> Path | None:
    """The repository file a relative link of a file in ``source_dir`` means.

    Generated Markdown is sometimes written for another place than where it lies (a table
    that is also appended to ``LEADERBOARD.md``), so after the file's own folder the link
    is tried from ``results/``, from the repository root and, for images, by name
    anywhere under ``results/``.
    """
    candidates = [source_dir / target, _repo_path(target), RESULTS / target, ROOT / target]
    if source_dir.resolve().is_relative_to(RESULTS):  # a results copy outside the repository: as if in place
        candidates.insert(1, ROOT / _results_uri(source_dir) / target)
    for path in candidates:
        if path.is_file() or (path.is_dir() and target.rstrip("/")):  # a folder: written as code, not linked
            return path
    if Path(target).suffix.lower() in IMAGE_SUFFIXES and RESULTS.is_dir():
        matches = sorted(RESULTS.rglob(Path(target).name))
        if matches:
            return matches[0]
    return None


def _retarget(markdown: str, source: Path, page_uri: str, docs_dir: Path, where: str) -> str:
    """Re-point the relative links of ``markdown`` (from file ``source``) at page ``page_uri``."""
    page_dir = posixpath.dirname(page_uri)

    def fix(target: str, is_image: bool) -> tuple[str | None, Path | None]:
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I) or target.startswith(("#", "/")):
            return target, None
        path_part, sep, anchor = target.partition("#")
        resolved = _resolve(path_part, source.parent)
        if resolved is None:
            log.warning("%s: %s %r of %s does not exist", where, "image" if is_image else "link", target,
                        _show(source))
            return None, None
        uri = _served_uri(resolved, docs_dir)
        if uri is None:
            if is_image:
                log.warning("%s: image %r of %s lies outside docs/ and results/, so the site cannot show it",
                            where, target, _show(source))
                return None, None
            return None, resolved  # a repository file the site does not serve: written as code
        return posixpath.relpath(uri, page_dir or ".") + (sep + anchor if sep else ""), None

    def md_link(m: re.Match) -> str:
        bang, text, target, title = m.groups()
        new, repo_file = fix(target, bool(bang))
        if new is None:  # not part of the site: the text stays, the target is written as code
            shown = _show(repo_file) if repo_file is not None else target
            return f"{text} (`{shown}`)" if text.strip("` ") != shown else f"`{shown}`"
        return f"{bang}[{text}]({new}{title})"

    def html_ref(m: re.Match) -> str:
        attr, quote, target = m.groups()
        new, repo_file = fix(target, attr.startswith("src"))
        if new is None:
            new = "#"
        return f"{attr}{quote}{new}{quote}"

    lines = markdown.splitlines()
    for i, line in list(_outside_fences(lines)):
        line = _MD_LINK.sub(md_link, line)
        lines[i] = _HTML_REF.sub(html_ref, line)
    return "\n".join(lines)


def _missing(path: str, where: str, what: str, pending: bool = False) -> str:
    if RESULTS.is_dir() and not pending:
        log.warning("%s: %s %s does not exist", where, what, path)
    else:
        log.info("%s: %s %s does not exist yet", where, what, path)
    return (f'!!! note "Not generated yet"\n    This part of the page shows `{path}`, which this checkout does not '
            f"have yet. It is written by `navzoo leaderboard` and the paper's table script.\n")


def _include(words, options, page_uri, docs_dir, where) -> str:
    out = []
    for rel in words:
        path = _repo_path(rel)
        if not path.is_file():
            out.append(_missing(rel, where, "included file", pending=options.get("pending") == "yes"))
            continue
        text = path.read_text(encoding="utf-8")
        if "level" in options:
            text = _shift_headings(text, int(options["level"]))
        out.append(_retarget(text, path, page_uri, docs_dir, where))
    return "\n\n".join(out)


def _tables(words, options, page_uri, docs_dir, where) -> str:
    level = int(options.get("level", 2))
    out = []
    for rel in words or ["results/tables"]:
        folder = _repo_path(rel)
        tables = sorted(folder.glob("*.md")) if folder.is_dir() else []
        if not tables:
            out.append(_missing(rel + "/*.md", where, "tables"))
        for path in tables:
            text = _shift_headings(path.read_text(encoding="utf-8"), level + 1)
            body = _retarget(text, path, page_uri, docs_dir, where)
            out.append(f"{'#' * level} {path.stem}\n\n*From `{_show(path)}`.*\n\n{body}")
    return "\n\n".join(out)


def _shown_images(markdown: str, page_uri: str) -> set[str]:
    page_dir = posixpath.dirname(page_uri)
    shown = set()
    for m in _MD_LINK.finditer(markdown):
        if m.group(1):
            shown.add(posixpath.normpath(posixpath.join(page_dir, m.group(3))))
    for m in _HTML_REF.finditer(markdown):
        if m.group(1).startswith("src"):
            shown.add(posixpath.normpath(posixpath.join(page_dir, m.group(3))))
    return shown


def _plots(words, page_uri, markdown_so_far) -> str:
    if not RESULTS.is_dir():
        return ""
    shown = _shown_images(markdown_so_far, page_uri)
    page_dir = posixpath.dirname(page_uri)
    out = []
    for path in sorted(RESULTS.rglob("*")):
        if path.suffix.lower() not in IMAGE_SUFFIXES or not path.is_file():
            continue
        uri = _results_uri(path)
        if uri in shown or not any(fnmatch.fnmatch(path.name, pattern) for pattern in words or ["*"]):
            continue
        shown.add(uri)
        caption = path.stem.replace("_", " ")
        out.append(f"![{caption}]({posixpath.relpath(uri, page_dir or '.')})\n\n*`{uri}`*")
    return "\n\n".join(out)


def _experiments(words, where) -> str:
    rows = []
    for paper in words:
        folder = PRESETS / paper
        if not folder.is_dir():
            log.info("%s: no preset folder %s yet", where, folder.relative_to(ROOT))
            rows.append(f"| `{paper}/...` | no preset folder `navzoo/zoo_configs/experiment/{paper}/` in this "
                        f"checkout | |")
            continue
        for path in sorted(folder.glob("*.yaml")):
            what, produced = [], []
            for line in path.read_text(encoding="utf-8").splitlines():
                if not line.startswith("#"):
                    break
                text = line.lstrip("#").strip()
                if text.startswith("@package"):
                    continue
                if text.lower().startswith("produced:"):
                    produced.append(text.partition(":")[2].strip())
                elif produced:
                    produced.append(text)
                else:
                    what.append(text)
            cells = [re.sub(r"(?<!`)\b([\w.*-]+/[\w./*-]*[\w*])", r"`\1`", " ".join(part)).replace("|", "\\|") or "-"
                     for part in (what, produced)]
            rows.append(f"| `experiment={paper}/{path.stem}` | {cells[0]} | {cells[1]} |")
    return "| preset | what it is | result files |\n|---|---|---|\n" + "\n".join(rows)


def _docstring(words, options) -> str:
    out = []
    for target in words:
        doc = inspect.getdoc(_import(target)) or ""
        if "level" in options:
            doc = _shift_headings(doc, int(options["level"]))
        out.append(doc)
    return "\n\n".join(out)


def _config(words) -> str:
    from navzoo.core.config import describe

    return "\n\n".join(describe(_import(target)) for target in words)


def _levels(words) -> str:
    import dataclasses

    def fmt(value) -> str:
        if isinstance(value, tuple):
            return " - ".join(fmt(v) for v in value)
        return f"{value:g}" if isinstance(value, float) else str(value)

    out = []
    for target in words:
        levels = _import(target)
        keys = sorted(levels)
        rows = ["| field | " + " | ".join(f"level {k}" for k in keys) + " |", "|---" + "|---:" * len(keys) + "|"]
        for f in dataclasses.fields(levels[keys[0]]):
            rows.append(f"| `{f.name}` | " + " | ".join(fmt(getattr(levels[k], f.name)) for k in keys) + " |")
        out.append("\n".join(rows))
    return "\n\n".join(out)


def _replace_spec_mentions(markdown: str, page_uri: str) -> str:
    page_dir = posixpath.dirname(page_uri)

    def link(m: re.Match) -> str:
        name = m.group(1) or m.group(2)
        return f"[the {name} paper page]({posixpath.relpath(SPEC_PAGES[name], page_dir or '.')})"

    return _SPEC_MD.sub(link, markdown)


def on_page_markdown(markdown: str, page, config, files) -> str:
    page_uri = page.file.src_uri
    where = page_uri
    docs_dir = Path(config["docs_dir"]).resolve()
    if page_uri.startswith("results/"):  # a generated page: repair its links the same way as an include
        return _retarget(markdown, Path(page.file.abs_src_path), page_uri, docs_dir, where)

    pieces, last = [], 0
    for m in _MARKER.finditer(markdown):
        pieces.append(markdown[last:m.start()])
        kind, (words, options) = m.group(1), _args(m.group(2))
        if kind == "config":
            pieces.append(_config(words))
        elif kind == "docstring":
            pieces.append(_replace_spec_mentions(_docstring(words, options), page_uri))
        elif kind == "levels":
            pieces.append(_levels(words))
        elif kind == "include":
            pieces.append(_include(words, options, page_uri, docs_dir, where))
        elif kind == "tables":
            pieces.append(_tables(words, options, page_uri, docs_dir, where))
        elif kind == "plots":
            pieces.append(_plots(words, page_uri, "".join(pieces)))
        elif kind == "experiments":
            pieces.append(_experiments(words, where))
        last = m.end()
    pieces.append(markdown[last:])
    return "".join(pieces)


def on_page_content(html: str, page, config, files) -> str:
    """Turn ``spec/<paper>.md`` in rendered docstrings into links to the paper pages."""
    if "spec/" not in html:
        return html

    def link(m: re.Match) -> str:
        target = files.get_file_from_path(SPEC_PAGES[m.group(1)])
        if target is None:
            return m.group(0)
        return f'<a href="{target.url_relative_to(page.file)}">the {m.group(1)} paper page</a>'

    return _SPEC_HTML.sub(link, html)
