"""The one atomic file writer: a temporary file beside the target, fsync, then ``os.replace``."""
from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

#: called with ``(target, sha256 hex of the bytes)`` once the bytes are on disk, just before the file takes the
#: target's name (:mod:`firetwin.outdir` records a report file as Firetwin's before it appears: a run killed
#: right after leaves no file that looks like the user's)
WRITE_OBSERVERS: list[Callable[[Path, str], None]] = []


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(target: str | os.PathLike[str], data: bytes | str) -> Path:
    """Write ``data`` (text is UTF-8 with ``\\n`` line ends) to ``target`` atomically and return its path.

    An interrupted or failed write leaves ``target`` as it was and removes the temporary file. The result gets
    ordinary permissions (``0o666`` minus the umask), not the ``0o600`` of :func:`tempfile.mkstemp`.

    Raises
    ------
    OSError
        With the target's name in the message when the folder cannot be written.
    """
    path = Path(target)
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    try:
        handle, temp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as error:
        if error.errno is None:
            raise
        raise OSError(error.errno, error.strerror, str(path)) from error
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(payload)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temp, 0o666 & ~_umask())
        if WRITE_OBSERVERS:
            digest = hashlib.sha256(payload).hexdigest()
            for observer in tuple(WRITE_OBSERVERS):
                observer(path, digest)
        os.replace(temp, path)
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        if isinstance(error, OSError) and error.errno is not None and not error.filename:
            raise OSError(error.errno, error.strerror, str(path)) from error
        raise
    return path
