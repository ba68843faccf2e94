"""The ``navzoo`` command: ``navzoo demo [...]``; more subcommands join as they land."""

from __future__ import annotations

import sys

__all__ = ["main"]

_COMMANDS = {"demo": "navzoo.zoo.demo"}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in _COMMANDS:
        known = ", ".join(sorted(_COMMANDS))
        print(f"usage: navzoo {{{known}}} [args]", file=sys.stderr)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    import importlib

    importlib.import_module(_COMMANDS[argv[0]]).main(argv[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
