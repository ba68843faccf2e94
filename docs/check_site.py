"""Check the built docs site in headless Chromium: pages load, every image decodes, no console errors.

    .venv/bin/python -m mkdocs build --strict && .venv/bin/python docs/check_site.py
    .venv/bin/python docs/check_site.py --site site --pages leaderboard/ papers/nav_risk/

Serves ``site/`` on 127.0.0.1 (a free port, ``http.server`` in a thread), opens each page in
Debian's Chromium (``/usr/bin/chromium``; playwright drives it, no downloaded browser), scrolls
to the bottom so that lazy images load, and checks:

* the page answers HTTP 200;
* every ``<img>`` has finished loading with ``naturalWidth > 0`` (a broken or missing image
  has 0);
* the console shows no error and no request failed or answered >= 400 (which also catches a
  font or script fetched from the network).

Prints one line per page and exits 1 naming the page and the failing image or error.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import shutil
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the leaderboard, every paper page, and the pages with the env GIFs; others with --pages
DEFAULT_PAGES = ("leaderboard/", "papers/nav_risk/", "papers/quad_gru_a3c/", "papers/attitude/", "papers/phd_slam/",
                 "papers/exploration/", "papers/roadmap/",
                 "", "envs/dynamic_obstacle_nav/", "envs/quad_depth_avoid/", "envs/gravity_from_image/",
                 "envs/explore_rooms/")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]

_IMAGES_JS = """async () => {
  // scroll through the page so that lazy images start loading, then wait for each one
  for (let y = 0; y < document.body.scrollHeight; y += window.innerHeight / 2) {
    window.scrollTo(0, y);
    await new Promise(r => setTimeout(r, 20));
  }
  const images = Array.from(document.images);
  for (const img of images) { img.loading = "eager"; }
  await Promise.all(images.map(img => img.complete ? null :
    new Promise(r => { img.addEventListener("load", r); img.addEventListener("error", r); setTimeout(r, 10000); })));
  return images.map(img => ({src: img.getAttribute("src"), url: img.currentSrc || img.src,
                            complete: img.complete, width: img.naturalWidth}));
}"""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:  # one line per page is printed instead
        pass


def serve(site: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    """Serve ``site`` on 127.0.0.1 at a free port in a daemon thread; returns the server and base URL."""
    handler = functools.partial(_QuietHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/"


def find_chromium() -> str:
    for candidate in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser")):
        if candidate and Path(candidate).exists():
            return candidate
    raise SystemExit("check_site: no chromium found; install it with: apt-get install -y chromium")


def check_page(browser, base: str, page_path: str) -> tuple[int, list[str]]:
    """The number of images of one page and its problems (empty when it passes)."""
    problems: list[str] = []
    page = browser.new_page()
    page.on("console", lambda msg: problems.append(f"console {msg.type}: {msg.text}")
            if msg.type == "error" else None)
    page.on("pageerror", lambda exc: problems.append(f"script error: {exc}"))
    page.on("requestfailed", lambda req: problems.append(f"request failed: {req.url} ({req.failure})"))
    page.on("response", lambda resp: problems.append(f"HTTP {resp.status}: {resp.url}")
            if resp.status >= 400 else None)
    try:
        response = page.goto(base + page_path, wait_until="load", timeout=30_000)
        if response is None or response.status != 200:
            problems.append(f"page answered HTTP {response.status if response else 'nothing'}")
            return 0, problems
        images = page.evaluate(_IMAGES_JS)
        page.wait_for_load_state("networkidle", timeout=15_000)
        for img in images:
            if not img["complete"] or img["width"] == 0:
                problems.append(f"image not decoded: {img['src']} ({img['url']})")
        return len(images), problems
    finally:
        page.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", type=Path, default=ROOT / "site", help="the built site (default: site/)")
    parser.add_argument("--pages", nargs="*", default=list(DEFAULT_PAGES), help="page paths under the site root")
    args = parser.parse_args(argv)
    if not (args.site / "index.html").is_file():
        print(f"check_site: {args.site} has no index.html; build it first (make docs)", file=sys.stderr)
        return 1
    from playwright.sync_api import sync_playwright

    server, base = serve(args.site)
    failed = 0
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
            try:
                for page_path in args.pages:
                    try:
                        n_images, problems = check_page(browser, base, page_path)
                    except Exception as exc:  # a timeout or a crashed tab is a failure of this page
                        n_images, problems = 0, [f"{type(exc).__name__}: {exc}".splitlines()[0]]
                    if problems:
                        failed += 1
                        print(f"FAIL /{page_path} ({n_images} images)")
                        for problem in problems:
                            print(f"     /{page_path}: {problem}")
                    else:
                        print(f"ok   /{page_path} ({n_images} images decoded, no console errors)")
            finally:
                browser.close()
    finally:
        server.shutdown()
    print(f"check_site: {len(args.pages) - failed} of {len(args.pages)} pages passed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
