"""What a command shows on the terminal besides its result: warnings, notes, the progress bar."""
from __future__ import annotations

import contextlib
import errno
import sys
from collections.abc import Iterator
from typing import Any, TextIO

from basis.text import one_line, terminal_safe
from firetwin.interrupt import checkpoint


class SafeStream:
    """A text stream that shows control characters as escapes (see :func:`basis.text.terminal_safe`); everything
    else (``fileno``, ``isatty``, ``encoding``, ``buffer`` ...) is the wrapped stream's."""

    def __init__(self, stream: TextIO | None) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        with _named_stdout_errors():
            if self._stream is None:  # started with stdout closed (``firetwin ... >&-``)
                raise OSError(errno.EBADF, "standard output is closed")
            self._stream.write(terminal_safe(text))
        return len(text)

    def flush(self) -> None:
        with _named_stdout_errors():
            if self._stream is not None:
                self._stream.flush()

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


@contextlib.contextmanager
def _named_stdout_errors() -> Iterator[None]:
    """An OSError writing stdout (a full disk, a closed stream) names it; a broken pipe stays as it is (the CLI ends
    quietly on one, as shell tools do)."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as error:
        if error.errno is None or error.filename:
            raise
        raise OSError(error.errno, error.strerror, "standard output") from None


@contextlib.contextmanager
def safe_stdout() -> Iterator[None]:
    """For the duration, whatever a command prints on stdout reaches the terminal without raw control characters
    (names and texts come from the user's drawing). JSON output stays byte-identical."""
    original = sys.stdout
    if isinstance(original, SafeStream):
        yield
        return
    sys.stdout = SafeStream(original)
    try:
        yield
    finally:
        if isinstance(sys.stdout, SafeStream):
            sys.stdout = original


#: the transient line a planning command shows on a terminal while its libraries load
LOADING = "firetwin: loading the libraries (numpy, numba, shapely, PyBullet) ..."


@contextlib.contextmanager
def loading_status(argv: list[str]) -> Iterator[None]:
    """For the duration (building the command line, which imports numpy, numba, shapely and PyBullet: 1-2 s, the
    first thing a run waits for), a planning command on a terminal shows :data:`LOADING` on stderr, then erases
    it, so the progress bar or any message starts on a clean line. Nothing without a terminal, with ``--quiet``,
    ``--help`` or for a command that does not plan."""
    from firetwin.warmup import talks_while_loading

    stream = sys.stderr
    show = talks_while_loading(argv) and stream is not None and stream.isatty()
    if show:
        stream.write(LOADING)
        stream.flush()
    try:
        yield
    finally:
        if show:
            stream.write("\r\x1b[K")  # back to the line's start, erase it
            stream.flush()


def warn(message: str) -> None:
    """One importer (or other) warning on stderr: ``warning: ...`` (shown even with ``--quiet``)."""
    print(f"warning: {one_line(message, limit=2000)}", file=sys.stderr)


def note(message: str) -> None:
    """A decision the command took on its own, on stderr: ``firetwin: ...``."""
    print(f"firetwin: {one_line(message, limit=2000)}", file=sys.stderr)


def eta_text(seconds: float) -> str:
    """A time left for a progress bar: ``42 s``, ``3 min 05 s``, ``1 h 02 min``.

    >>> eta_text(42.4), eta_text(185), eta_text(3725)
    ('42 s', '3 min 05 s', '1 h 02 min')
    """
    s = int(round(max(0.0, seconds)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


class Progress:
    """A tqdm bar on stderr when it is a terminal (and not ``--quiet``); silent otherwise.

    Calling it with a stage name counts the previous stage as done; every call is also an interrupt checkpoint.
    """

    def __init__(self, total: int, enabled: bool) -> None:
        from firetwin.warmup import set_announce

        set_announce(enabled)  # a first run's kernel compile is announced unless --quiet
        self._bar = None
        self._started = False
        self._count_t0: float | None = None
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, file=sys.stderr, leave=False,
                             bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}]")

    def __call__(self, stage: str) -> None:
        checkpoint(stage)
        if self._bar is not None:
            if self._started:
                self._bar.update(1)
            self._started = True
            self._bar.set_description(stage)

    def count(self, done: int, total: int) -> None:
        """For task pools: ``done`` of ``total`` finished; the bar shows the estimated time left (the mean time per
        finished task so far times the tasks left)."""
        checkpoint()
        if self._bar is not None:
            import time

            now = time.monotonic()
            if self._count_t0 is None or done == 0:
                self._count_t0 = now
            self._bar.total = total
            self._bar.n = done
            if 0 < done < total:
                self._bar.set_postfix_str(f"ETA {eta_text((now - self._count_t0) / done * (total - done))}",
                                          refresh=False)
            self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
