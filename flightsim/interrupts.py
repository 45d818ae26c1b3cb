"""Stopping a command cleanly on SIGINT or SIGTERM.

Python turns SIGINT (Ctrl-C) into ``KeyboardInterrupt``, but SIGTERM — what ``kill``, ``timeout``
and batch schedulers send — ends the process at once, leaving a summary.json whose unfinished
runs still read ``"pending"``. Inside :func:`stop_on_signals` both signals raise :class:`Stopped`,
a ``KeyboardInterrupt``, so the runner's interrupt path runs for either: the finished runs are
kept and the rest are marked ``"interrupted"``. Only the first signal raises; a repeat while that
summary is being written is ignored, so the write completes. The CLI exits with 128 + the signal
number (130 for SIGINT, 143 for SIGTERM), the shell's convention.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

#: The signals that stop a command cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Stopped(KeyboardInterrupt):
    """Raised by :func:`stop_on_signals` when a stop signal arrives.

    Parameters
    ----------
    signum
        The signal received.
    """

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        super().__init__(self.signal_name)

    @property
    def signal_name(self) -> str:
        """The signal's name, e.g. ``"SIGTERM"``."""
        return signal.Signals(self.signum).name

    @property
    def exit_status(self) -> int:
        """128 + the signal number (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum


@contextmanager
def stop_on_signals(signums: tuple[signal.Signals, ...] = STOP_SIGNALS) -> Iterator[None]:
    """Raise :class:`Stopped` on the first of ``signums`` while the block runs.

    A signal that was ignored when the block started (``SIG_IGN``, as a shell leaves SIGINT for
    a background job) stays ignored. Outside the main thread, where Python cannot install signal
    handlers, the block runs unchanged. The previous handlers come back on exit.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    stopping = False

    def handler(signum: int, frame: FrameType | None) -> None:
        nonlocal stopping
        if stopping:  # the first signal is already unwinding; let its clean-up finish
            return
        stopping = True
        raise Stopped(signum)

    previous = {s: signal.getsignal(s) for s in signums}
    for s, old in previous.items():
        if old is not signal.SIG_IGN:
            signal.signal(s, handler)
    try:
        yield
    finally:
        for s, old in previous.items():
            signal.signal(s, signal.SIG_DFL if old is None else old)
