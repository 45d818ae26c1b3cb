"""Stopping a command cleanly on SIGINT or SIGTERM.

Python turns SIGINT (Ctrl-C) into ``KeyboardInterrupt``, but SIGTERM — what ``kill``, ``timeout``
and batch schedulers send — ends the process at once, leaving a summary.json whose unfinished
runs still read ``"pending"``. Inside :func:`stop_on_signals` both signals raise :class:`Stopped`,
a ``KeyboardInterrupt``, so the runner's interrupt path runs for either: the finished runs are
kept and the rest are marked ``"interrupted"``. Only the first signal raises; a repeat while that
summary is being written is ignored, so the write completes. The CLI exits with 128 + the signal
number (130 for SIGINT, 143 for SIGTERM), the shell's convention.

Python cannot raise out of some callbacks — a ctypes callback such as llvmlite's, called while
numba writes its cache, or a ``__del__`` — and prints "Exception ignored" with a traceback
instead, then carries on as if no signal had come. Inside the block such a swallowed
:class:`Stopped` is kept quiet and the signal sent again a moment later, when the callback has
returned, so the command still stops.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

#: The signals that stop a command cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: How long after a swallowed :class:`Stopped` its signal is sent again (s).
RESEND_AFTER_S = 0.05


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
    swallowed_stop: Stopped | None = None  # a Stopped a callback swallowed, not yet raised again
    resend: threading.Timer | None = None

    def handler(signum: int, frame: FrameType | None) -> None:
        nonlocal stopping, swallowed_stop
        if stopping:  # the first signal is already unwinding; let its clean-up finish
            return
        stopping, swallowed_stop = True, None
        raise Stopped(signum)

    default_hook = sys.unraisablehook

    def unraisable_hook(unraisable: sys.UnraisableHookArgs) -> None:
        nonlocal stopping, swallowed_stop, resend
        if not isinstance(unraisable.exc_value, Stopped):
            default_hook(unraisable)
            return
        # A callback swallowed the stop: arm the handler again, resend once it has returned.
        stopping, swallowed_stop = False, unraisable.exc_value
        resend = threading.Timer(RESEND_AFTER_S, os.kill, (os.getpid(), swallowed_stop.signum))
        resend.daemon = True
        resend.start()

    previous = {s: signal.getsignal(s) for s in signums}
    for s, old in previous.items():
        if old is not signal.SIG_IGN:
            signal.signal(s, handler)
    sys.unraisablehook = unraisable_hook
    ended_cleanly = False
    try:
        yield
        ended_cleanly = True
    finally:
        if resend is not None:
            resend.cancel()
            resend.join()
        left_over = swallowed_stop
        stopping = True  # a resent signal still on its way is not raised again
        sys.unraisablehook = default_hook
        for s, old in previous.items():
            signal.signal(s, signal.SIG_DFL if old is None else old)
    if ended_cleanly and left_over is not None:  # the block ended before the resend landed
        raise Stopped(left_over.signum)
