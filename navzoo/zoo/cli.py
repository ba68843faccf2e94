"""The ``navzoo`` command (also ``python -m navzoo``): ``navzoo COMMAND [args]``.

``train`` is a hydra app (its arguments are hydra overrides, ``-m`` for sweeps); the others
take ordinary options (``navzoo evaluate --help``). Run from a checkout of the repository,
``train`` also finds the research variants in ``experiments/<paper>/configs/`` (they are not
part of the installed package).
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

__all__ = ["main", "COMMANDS", "research_searchpath"]

# command -> (module with main(), one line of help)
COMMANDS = {
    "train": ("navzoo.zoo.train", "train an agent (hydra overrides: experiment=quad/gru_a3c_cl seed=0; -m sweeps)"),
    "evaluate": ("navzoo.zoo.evaluate", "score a run folder, a checkpoint or a classical policy on a fixed-seed suite "
                                        "(--wrapper slam[:KEY=VALUE,...] adds wrappers)"),
    "leaderboard": ("navzoo.zoo.leaderboard", "rebuild results/LEADERBOARD.md, results/tables/*.md and the plots"),
    "demo": ("navzoo.zoo.demo", "train TD3 for a few minutes, evaluate it, print its leaderboard row"),
    "dataset": ("navzoo.zoo.dataset", "write a GravityFromImage-v0 frame dataset to disk"),
    "slam-benchmark": ("navzoo.zoo.slam_benchmark",
                       "run the SLAM Monte-Carlo benchmark of paper 002 (resumable; --quick for a smoke test)"),
    "explore-maps": ("navzoo.zoo.explore_maps",
                     "replay explore_rooms episodes and store their final maps for the leaderboard's map figure"),
}
_HYDRA_APPS = {"train"}
EXPERIMENTS = Path("experiments")  # a checkout's lab notebook, relative to where navzoo runs


def research_searchpath(root: str | Path = EXPERIMENTS) -> str | None:
    """The ``hydra.searchpath=[...]`` override that finds ``<root>/<paper>/configs``, or None without any."""
    folders = sorted(p for p in Path(root).glob("*/configs") if p.is_dir())
    if not folders:
        return None
    return "hydra.searchpath=[" + ",".join(f"file://{p.as_posix()}" for p in folders) + "]"


def _usage() -> str:
    from navzoo import __version__

    width = max(map(len, COMMANDS))
    lines = [f"navzoo {__version__}: Gymnasium navigation and state-estimation envs with a baselines zoo", "",
             "usage: navzoo COMMAND [args]   (navzoo COMMAND --help for its options)", "", "commands:"]
    lines += [f"  {name:<{width}}  {text}" for name, (_, text) in COMMANDS.items()]
    lines += ["", "  --version   print the navzoo version"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "--version":
        from navzoo import __version__

        print(f"navzoo {__version__}")
        return 0
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else 2
    if argv[0] not in COMMANDS:
        print(f"navzoo: unknown command {argv[0]!r}; choose one of {', '.join(COMMANDS)}\n\n{_usage()}",
              file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[argv[0]][0])
    if argv[0] in _HYDRA_APPS:
        extra = research_searchpath()
        if extra and not any(a.startswith("hydra.searchpath") for a in argv[1:]):
            argv.append(extra)
        sys.argv = [f"navzoo {argv[0]}", *argv[1:]]  # hydra parses sys.argv itself
        module.main()
        return 0
    result = module.main(argv[1:])
    return result if isinstance(result, int) else 0


if __name__ == "__main__":
    sys.exit(main())
