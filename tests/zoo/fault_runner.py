"""Run ``navzoo train`` with one fault injected at a known point (for tests/zoo/test_faults.py).

    python tests/zoo/fault_runner.py FAULT -- OVERRIDES...

FAULT is one of
- ``term_at_step:K``: SIGTERM to this process at the K-th SB3 callback step;
- ``term_at_batch:K``: SIGTERM to this process after the K-th optimiser step (gravity CNN);
- ``kill_in_write:PATTERN:K``: at the K-th atomic write of a file whose name contains PATTERN
  (sidecars ``*.sha256`` not counted),
  write half of its bytes to the temporary file, then SIGKILL this process (a kill in the
  middle of a checkpoint write);
- ``enospc:PATTERN:K``: the K-th atomic write of such a file fails with ``OSError(ENOSPC)``
  after half of its bytes (a full disk / quota);
- ``none``.
The injection wraps the functions the code already calls, so the code under test is the
shipped code, unchanged.
"""

from __future__ import annotations

import errno
import os
import signal
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _count(k: int):
    state = {"n": 0}

    def hit() -> bool:
        state["n"] += 1
        return state["n"] == k

    return hit


def install(fault: str) -> None:
    kind, *args = fault.split(":")
    if kind == "none":
        return
    if kind == "term_at_step":
        from navzoo.callbacks.checkpoint import RunCheckpointCallback

        hit, original = _count(int(args[0])), RunCheckpointCallback._on_step

        def on_step(self):
            if hit():
                os.kill(os.getpid(), signal.SIGTERM)
            return original(self)

        RunCheckpointCallback._on_step = on_step
        return
    if kind == "term_at_batch":
        import torch

        hit, original = _count(int(args[0])), torch.optim.Adam.step

        def step(self, *a, **kw):
            out = original(self, *a, **kw)
            if hit():
                os.kill(os.getpid(), signal.SIGTERM)
            return out

        torch.optim.Adam.step = step
        return
    if kind in ("kill_in_write", "enospc"):
        import contextlib

        from navzoo.core import atomic

        pattern, hit, original = args[0], _count(int(args[1])), atomic.atomic_write

        class HalfFile:
            """Passes writes through until the fault: then half of what was asked, and the fault."""

            def __init__(self, f):
                self.f = f

            def write(self, data):
                self.f.write(bytes(data)[: len(data) // 2] if isinstance(data, bytes | bytearray | memoryview)
                             else data[: len(data) // 2])
                self.f.flush()
                if kind == "kill_in_write":
                    os.kill(os.getpid(), signal.SIGKILL)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

            def __getattr__(self, name):
                return getattr(self.f, name)

        @contextlib.contextmanager
        def faulty(path, mode="wb"):
            name = Path(path).name
            with original(path, mode) as f:  # a data file, not its checksum sidecar
                yield HalfFile(f) if pattern in name and not name.endswith(".sha256") and hit() else f

        atomic.atomic_write = faulty
        return
    raise SystemExit(f"unknown fault {fault!r}")


def main() -> None:
    fault, sep, *overrides = sys.argv[1:]
    if sep != "--":
        raise SystemExit("usage: fault_runner.py FAULT -- OVERRIDES...")
    sys.path.insert(0, str(ROOT))
    install(fault)
    from navzoo.zoo.cli import main as navzoo_main

    sys.exit(navzoo_main(["train", *overrides]))


if __name__ == "__main__":
    main()
