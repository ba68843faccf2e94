"""The ``navzoo`` command: ``navzoo {train,evaluate,leaderboard,demo,dataset} [...]``.

``train`` is a hydra app (its arguments are hydra overrides, ``-m`` for sweeps); the others
take ordinary options (``navzoo evaluate --help``).
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["main"]

_COMMANDS = {
    "train": "navzoo.zoo.train",
    "evaluate": "navzoo.zoo.evaluate",
    "leaderboard": "navzoo.zoo.leaderboard",
    "demo": "navzoo.zoo.demo",
    "dataset": "navzoo.zoo.dataset",
}
_HYDRA_APPS = {"train"}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in _COMMANDS:
        known = ", ".join(_COMMANDS)
        if argv and argv[0] not in ("-h", "--help"):
            print(f"navzoo: unknown command {argv[0]!r}; choose one of {known}", file=sys.stderr)
        print(f"usage: navzoo {{{known}}} [args]   (navzoo COMMAND --help for details)", file=sys.stderr)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    module = importlib.import_module(_COMMANDS[argv[0]])
    if argv[0] in _HYDRA_APPS:
        sys.argv = [f"navzoo {argv[0]}", *argv[1:]]  # hydra parses sys.argv itself
        module.main()
        return 0
    result = module.main(argv[1:])
    return result if isinstance(result, int) else 0


if __name__ == "__main__":
    sys.exit(main())
