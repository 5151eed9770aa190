"""Ctrl-C (SIGINT) and SIGTERM: take effect at once, end with one line and exit 130 (143 for SIGTERM).

The command line installs :func:`install_early` as the very first thing the ``firetwin`` process does (before the
heavy imports): a signal that arrives then is only recorded, and :func:`handling` (entered by
:func:`firetwin.cli.main`) raises it as :class:`KeyboardInterrupt` as soon as ``main`` runs. Inside
:func:`handling` a signal raises :class:`KeyboardInterrupt` immediately, wherever the main thread is (an import, the
planner, the physics loop), except inside :func:`protected` regions (the bookkeeping of the output folder), where it
is held until the region ends. A library that swallows the exception (some wrap imports in ``except
BaseException``) cannot turn the run into a success: the signal stays recorded, :func:`checkpoint` (between stages,
in the progress callback) raises it again and the CLI checks :func:`was_interrupted` before it reports anything.
"""
from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Iterator
from types import FrameType

#: exit code of an invocation ended by each signal (128 + the signal's number, as shells report it)
EXIT_CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _State:
    """The process's interrupt state (the signal handler and the main thread share it)."""

    def __init__(self) -> None:
        self.signum = 0  # the first signal received (0: none)
        self.armed = False  # inside handling(): raise at once (else only record)
        self.protected = 0  # depth of protected() regions: hold the signal
        self.exiting = False  # the interrupt is being handled: record further signals, never raise again
        self.raised_at = -1e9  # monotonic time the handler last raised (a second signal within 1 s is not raised)


_STATE = _State()


def _handler(signum: int, frame: FrameType | None) -> None:
    if not _STATE.signum:
        _STATE.signum = signum
    if _STATE.armed and not _STATE.protected and not _STATE.exiting:
        now = time.monotonic()
        if now - _STATE.raised_at >= 1.0:  # a repeated Ctrl-C must not cut the clean-up of the first one
            _STATE.raised_at = now
            raise KeyboardInterrupt


def install_early() -> None:
    """Record SIGINT/SIGTERM from now on (main thread only): called at the top of the CLI module in the process."""
    if threading.current_thread() is threading.main_thread():
        for number in SIGNALS:
            signal.signal(number, _handler)


@contextlib.contextmanager
def handling() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`KeyboardInterrupt` at once for the duration (a signal recorded before,
    by :func:`install_early`, raises at the first :func:`checkpoint`). Main thread only; elsewhere a no-op."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {number: signal.getsignal(number) for number in SIGNALS}
    early = _STATE.signum if previous[signal.SIGINT] is _handler else 0
    _STATE.signum, _STATE.protected, _STATE.exiting, _STATE.armed = early, 0, False, True
    _STATE.raised_at = -1e9
    for number in SIGNALS:
        signal.signal(number, _handler)
    try:
        yield  # the caller's first checkpoint() raises a signal recorded before
    finally:
        _STATE.armed = False
        for number, handler in previous.items():
            signal.signal(number, handler if handler is not None else signal.SIG_DFL)


#: the former name of :func:`handling`
deferred_interrupts = handling


def checkpoint(_stage: str = "") -> None:
    """Raise :class:`KeyboardInterrupt` if a signal arrived (and was swallowed, or held by :func:`protected`)."""
    if _STATE.signum and _STATE.armed and not _STATE.exiting and not _STATE.protected:
        raise KeyboardInterrupt


@contextlib.contextmanager
def protected() -> Iterator[None]:
    """A region a signal must not cut in two (writing the output folder's manifest): the signal waits for its end."""
    _STATE.protected += 1
    try:
        yield
    finally:
        _STATE.protected -= 1
    checkpoint()


@contextlib.contextmanager
def interruptible() -> Iterator[None]:
    """A region where a signal raises at once (every region but :func:`protected` ones does now; kept for callers)."""
    checkpoint()
    yield
    checkpoint()


def begin_exit() -> None:
    """The interrupt is being handled: from now on signals are only recorded (the clean-up runs to its end)."""
    _STATE.exiting = True


def was_interrupted() -> bool:
    """Whether SIGINT or SIGTERM arrived during the current :func:`handling`."""
    return bool(_STATE.signum)


def exit_code() -> int:
    """130 for SIGINT (or a KeyboardInterrupt without a signal), 143 for SIGTERM."""
    return EXIT_CODES.get(signal.Signals(_STATE.signum), 130) if _STATE.signum else 130
