"""Result files: where they live, how they are named, and the names of the canonical rows.

Every number navzoo reports is built from a result file under ``results/`` (the repository's
one home for them): suite results ``results/<suite>/<experiment>__seed<k>.json`` written by
``navzoo evaluate`` (and, for the quadrotor's milestone curves, by
``python -m navzoo.zoo.tables.quad --runs ...``), and estimator tables' data
(``results/attitude_*.json``). ``navzoo leaderboard`` turns them into
``results/LEADERBOARD.md``, ``results/tables/*.md`` and ``results/plots/*.png``.

Canonical experiments are named ``<paper>/<row>`` (``quad/gru_a3c_cl``), the path of their
preset under ``zoo_configs/experiment/``. Result files written before the presets got those
names carry the research name of the preset that produced them (``quad_gru_a3c_cl_n20_f4_mreg_n10_ln``);
:data:`LEGACY_NAMES` maps each canonical row to it, so old and new files pool under one row.
Each pair is checked by a test: the canonical preset composes to the same training config
as the research preset it replaces (``tests/zoo/test_presets.py``).

Every result file written now carries a ``provenance`` record (``navzoo.zoo.provenance``).
A file that cannot be read (not JSON: truncated, zeroed, bit-flipped; or lacking what its
table needs) raises ``ValueError`` naming it; the rebuild's loaders take an ``on_error``
(:class:`SkippedFiles`) instead, which skips such a file with a one-line warning.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

from navzoo.agents.a3c.agent import AVERAGED_SUFFIX  # a run's milestones played with its weight average

__all__ = ["RESULTS_DIR", "LEGACY_NAMES", "CANONICAL_NAMES", "canonical_name", "result_path", "read_json", "warn",
           "SkippedFiles", "OnError", "load_checked"]

RESULTS_DIR = Path("results")

# canonical row -> the experiment name its landed result files carry
LEGACY_NAMES: dict[str, str] = {
    "nav_risk/td3": "nav_td3",
    "nav_risk/td3_cp": "nav_td3_cp",
    "nav_risk/td3_iou": "nav_td3_iou",
    "nav_risk/td3_risk": "nav_td3_risk",
    "nav_risk/td3_flat": "nav_td3_flat",
    "quad/a3c": "quad_a3c_n20_f4_mreg_n10_ln",
    "quad/gru_a3c": "quad_gru_a3c_n20_f4_mreg_n10_ln",
    "quad/gru_a3c_cl": "quad_gru_a3c_cl_n20_f4_mreg_n10_ln",
    "quad/gru_a3c_cl_mpred": "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred",
    "quad/a3c_no_movers": "quad_a3c_n20_f4_mreg_n10_ln_static",
    "quad/gru_a3c_no_movers": "quad_gru_a3c_n20_f4_mreg_n10_ln_static",
    "quad/gru_a3c_cl_no_movers": "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static",
    "quad/paper_a3c": "quad_a3c",
    "quad/paper_gru_a3c": "quad_gru_a3c",
    "quad/paper_gru_a3c_cl": "quad_gru_a3c_cl",
    "quad/a2c": "quad_a2c",
    "quad/recurrent_ppo": "quad_recurrent_ppo",
    "attitude/gravity_mle": "gravity_mle",
    "attitude/gravity_mle_faithful": "gravity_mle_faithful",
    "attitude/gravity_regression": "gravity_regression",
}
CANONICAL_NAMES: dict[str, str] = {old: new for new, old in LEGACY_NAMES.items()}


def canonical_name(experiment: str) -> str:
    """The canonical row name of an experiment name found in a result file (unchanged if it has none).

    ``<legacy>_averaged`` (a weight average's evaluations) maps to ``<canonical>_averaged``."""
    if experiment in CANONICAL_NAMES:
        return CANONICAL_NAMES[experiment]
    base = experiment.removesuffix(AVERAGED_SUFFIX)
    if base != experiment and base in CANONICAL_NAMES:
        return CANONICAL_NAMES[base] + AVERAGED_SUFFIX
    return experiment


def result_path(results_dir: str | Path, suite: str, experiment: str, seed: int) -> Path:
    """``<results_dir>/<suite>/<experiment>__seed<k>.json``; a ``/`` in a canonical name becomes ``.``."""
    return Path(results_dir) / suite / f"{experiment.replace('/', '.')}__seed{int(seed)}.json"


def read_json(path: str | Path) -> dict:
    """A result file's content; a file that is not valid JSON (or not UTF-8) raises ``ValueError`` naming it."""
    path = Path(path)
    try:
        return json.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(f"result file {path} is not valid JSON: not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"result file {path} is not valid JSON: {exc}") from None


def warn(message: str) -> None:
    """One line on stderr (through tqdm, so a progress bar on the terminal stays whole)."""
    from tqdm.auto import tqdm

    tqdm.write(message, file=sys.stderr)


OnError = Callable[[Path, str], None]  # (file, message naming it): a loader's handler for a file it cannot use


class SkippedFiles:
    """An ``on_error`` handler that skips: records each file once and warns about it in one line.

    ``files``: {path: message}; truthy when anything was skipped (``navzoo leaderboard`` then
    exits with :data:`navzoo.zoo.leaderboard.EXIT_SKIPPED`)."""

    def __init__(self, warn: Callable[[str], None] = warn, prefix: str = "navzoo leaderboard: skipped: "):
        self.files: dict[Path, str] = {}
        self._warn, self._prefix = warn, prefix

    def __call__(self, path: Path, message: str) -> None:
        path = Path(path)
        if path not in self.files:
            self.files[path] = message
            self._warn(self._prefix + " ".join(message.split()))  # one line, whatever the message holds

    def __len__(self) -> int:
        return len(self.files)

    def __bool__(self) -> bool:
        return bool(self.files)


def load_checked(path: Path, check: Callable[[Path, object], object], on_error: OnError | None = None):
    """``check(path, read_json(path))`` (which raises ``ValueError`` naming the file when it is unusable).

    With ``on_error`` an unusable file is handed to it and None returned; without, the error raises."""
    try:
        return check(path, read_json(path))
    except ValueError as exc:
        if on_error is None:
            raise
        on_error(path, str(exc))
        return None
