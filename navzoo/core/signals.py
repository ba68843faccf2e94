"""Graceful stops of long runs: SIGINT (Ctrl-C) and SIGTERM (``kill``, a SLURM preemption).

``StopRequest`` is a signal handler that only records the signal; the training loop polls
``request.signum`` at a point where stopping is safe (between SB3 steps, between batches,
between A3C messages), writes a final checkpoint there and exits with ``exit_code``
(128 + the signal number, as a shell reports a signal death). Raising KeyboardInterrupt from
the handler could land inside TensorBoard's writer, a queue or a file write while they hold
a lock; polling keeps every stop at a known point. A second signal raises at once.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["StopRequest", "stop_on_signals", "STOP_SIGNALS"]

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """Records the first stop signal; a second one raises KeyboardInterrupt at once."""

    def __init__(self):
        self.signum: int | None = None

    def __call__(self, signum, frame):
        if self.signum is not None:
            raise KeyboardInterrupt(f"signal {signum} (second)")
        self.signum = signum

    @property
    def requested(self) -> bool:
        """True once a stop signal arrived."""
        return self.signum is not None

    @property
    def name(self) -> str:
        """The signal's name (``SIGTERM``), or ``''``."""
        return "" if self.signum is None else signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """128 + the signal number (130 for SIGINT, 143 for SIGTERM); 0 when none arrived."""
        return 0 if self.signum is None else 128 + int(self.signum)


@contextlib.contextmanager
def stop_on_signals(request: StopRequest | None = None) -> Iterator[StopRequest]:
    """Install ``request`` for SIGINT and SIGTERM (in the main thread only) and restore the old handlers after."""
    request = request if request is not None else StopRequest()
    in_main = threading.current_thread() is threading.main_thread()
    previous = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS} if in_main else {}
    for sig in previous:
        signal.signal(sig, request)
    try:
        yield request
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
