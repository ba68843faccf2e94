"""README.md is a user's guide: short, opens with the two commands, has Install, and its Python snippets run."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from .zoo_helpers import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")
SNIPPETS = re.findall(r"```python\n(.*?)```", README, re.S)


def test_readme_is_short_and_opens_with_the_two_commands():
    assert len(README.splitlines()) <= 250 and len(README.encode()) <= 20 * 1024
    first_block = re.match(r"```bash\n(.*?)```", README, re.S)
    assert first_block, "README must open with a bash block"
    commands = [line.split("#")[0].strip() for line in first_block.group(1).splitlines() if line.strip()]
    assert commands == ["make demo", "make test"]
    assert "\n## Install\n" in README and "pip install -e ." in README


@pytest.mark.parametrize("snippet", SNIPPETS, ids=[f"python_block_{i}" for i in range(len(SNIPPETS))])
def test_readme_python_snippets_run(snippet):
    prelude = "import gymnasium as gym\n" if "gym." in snippet and "import gymnasium" not in snippet else ""
    out = subprocess.run([sys.executable, "-c", prelude + snippet], cwd=ROOT, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
