"""The output folder of a command: checked before any work, locked while written, only Firetwin's own files removed.

``firetwin run --out DIR`` must never leave a ``report.html`` of one run beside a ``result.json`` of another, nor a
previous run's report that looks current after a failure, and it must never remove a file that Firetwin did not
write. :class:`OutDir` validates the folder at once (not a file, writable), takes an exclusive lock on
``DIR/.firetwin.lock`` (a second run into the same folder waits for the first), removes the previous report files
*that Firetwin wrote* and the command writes its new files while holding the lock.

What Firetwin wrote is recorded in ``DIR/.firetwin-manifest.json``: for every file a command wrote there, its size
and SHA-256 and the id of the run that wrote it. A file is removed only when it is listed there and still has the
recorded content (a file the user wrote, copied in, or edited afterwards is never touched), and never when it is one
of the invocation's inputs (:func:`protect_inputs`).
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import os
import sys
import tempfile
import time
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path
from types import TracebackType
from typing import Any

from basis.atomic import WRITE_OBSERVERS, write_atomic
from basis.errors import ConfigError
from firetwin.interrupt import protected

LOCK_NAME = ".firetwin.lock"
MANIFEST_NAME = ".firetwin-manifest.json"
MANIFEST_SCHEMA = 1

#: files named on the command line (inputs): never removed, whatever the manifest says
_PROTECTED: set[tuple[int, int]] = set()
#: the run ids of the OutDir holds of this process (its own files may go whatever their time)
_OWN_RUNS: set[str] = set()


def protect_inputs(paths: Iterable[str | os.PathLike[str]]) -> None:
    """Mark the files an invocation reads (its drawing, path file, layer map ...) as never to be removed (replaces
    the previous invocation's set: one invocation at a time per process)."""
    _PROTECTED.clear()
    for path in paths:
        with contextlib.suppress(OSError, ValueError):
            info = os.stat(path)
            _PROTECTED.add((info.st_dev, info.st_ino))


def is_input(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is one of the files the invocation reads (:func:`protect_inputs`)."""
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return False
    return (info.st_dev, info.st_ino) in _PROTECTED


def check_out_file(path: Path, *, flag: str, replaceable: Callable[[Path], bool] | None = None,
                   force: bool = False, fix: str = "choose another name") -> Path:
    """An output file Firetwin may write: ConfigError naming ``flag`` before any work otherwise.

    Never a symbolic link, a folder or another non-regular file (a device, a FIFO), never one of the invocation's
    inputs, never under a path that is not a folder; an existing regular file only when ``replaceable(path)`` says
    Firetwin wrote it (or with ``force``).
    """
    text = str(path)
    if not text.strip():
        raise ConfigError(f"{flag}: give a file name")
    try:
        if path.is_symlink():
            raise ConfigError(f"{flag}: {text} is a symbolic link; give the real path of the file")
        exists = path.exists()
        if exists and path.is_dir():
            raise ConfigError(f"{flag}: {text} is a folder; give the name of a file (in it, or elsewhere)")
        if exists and not path.is_file():
            raise ConfigError(f"{flag}: {text} is not a regular file (a device, a FIFO or a socket): {fix}")
        parent = next((p for p in (path.parent, *path.parent.parents) if os.path.lexists(p)), None)
        if parent is not None and not parent.is_dir():
            raise ConfigError(f"{flag}: {parent} is not a folder, so {text} cannot be written there")
    except OSError as error:
        raise ConfigError(f"{flag}: {text}: {error.strerror or error}") from None
    if exists and is_input(path):
        raise ConfigError(f"{flag}: {text} is an input of this command; give another file name")
    if exists and not force and replaceable is None:
        raise ConfigError(f"{flag}: {text} exists; {fix}")
    if exists and not force and replaceable is not None and not replaceable(path):
        raise ConfigError(f"{flag}: {text} exists and was not written by Firetwin (or was changed since); move it "
                          f"away or {fix}")
    return path


def check_out_dir(path: Path, *, flag: str = "--out") -> Path:
    """Create ``path`` if needed and prove it writable; ConfigError naming the flag otherwise.

    Raises
    ------
    ConfigError
        Empty name, an existing file, or a folder that cannot be created or written.
    """
    if not str(path).strip():
        raise ConfigError(f"{flag}: the output folder must not be empty")
    try:
        if path.exists() and not path.is_dir():
            raise ConfigError(f"{flag}: {path} exists and is not a folder")
    except OSError as error:  # e.g. a name too long for the file system
        raise ConfigError(f"{flag}: {path}: {error.strerror or error}") from None
    try:
        path.mkdir(parents=True, exist_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".firetwin-write-test.", dir=path)
        os.close(handle)
        os.unlink(probe)
    except OSError as error:
        reason = error.strerror or str(error)
        raise ConfigError(f"{flag}: cannot write into {path} ({reason})") from None
    return path


def _digest(path: Path) -> str | None:
    """SHA-256 of a regular file (None if it is missing or not a regular file)."""
    try:
        if not path.is_file() or path.is_symlink():
            return None
        sha = hashlib.sha256()
        with path.open("rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                sha.update(block)
        return sha.hexdigest()
    except OSError:
        return None


def _identity(path: Path) -> tuple[int, int, int, int] | None:
    try:
        info = path.lstat()
    except OSError:
        return None
    return (info.st_dev, info.st_ino, info.st_mtime_ns, info.st_size)


def read_manifest(folder: Path) -> dict[str, Any]:
    """The folder's manifest of Firetwin-written files (an empty one if missing or unreadable)."""
    try:
        data = json.loads((folder / MANIFEST_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {"schema": MANIFEST_SCHEMA, "files": {}}
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, dict):
        return {"schema": MANIFEST_SCHEMA, "files": {}}
    clean = {name: entry for name, entry in files.items()
             if isinstance(name, str) and "/" not in name and isinstance(entry, dict)
             and isinstance(entry.get("sha256"), str)}
    return {**data, "files": clean}


def owned_by_firetwin(folder: Path, name: str, manifest: dict[str, Any] | None = None) -> bool:
    """Whether ``folder/name`` is a file Firetwin wrote and nobody changed since (and not an input)."""
    entry = (manifest if manifest is not None else read_manifest(folder))["files"].get(name)
    path = folder / name
    if entry is None or _digest(path) != entry["sha256"]:
        return False
    with contextlib.suppress(OSError):
        info = path.stat()
        if (info.st_dev, info.st_ino) in _PROTECTED:
            return False
    return True


class OutDir:
    """An exclusive hold on an output folder (context manager).

    Parameters
    ----------
    path : Path
        The folder (created if missing).
    files : iterable of str
        The report files this command writes there; the previous ones that Firetwin wrote are removed on entry,
        and the ones written while the folder is held are recorded in the manifest on exit.
    wait_s : float
        How long to wait for another run holding the folder before saying it is busy.
    written_before_ns : int, optional
        Remove only files written before this time (``time.time_ns()``) or by this process: a failed invocation
        clears the reports that were there when it started, never those of a run that ended while it waited.
    claim : bool
        Refuse (ConfigError naming ``flag``) a folder where one of ``files`` is an input of the invocation, a link or
        not a regular file: the command would write over it. False only to clear a folder without writing into it
        (:func:`clear_stale`).
    """

    def __init__(self, path: Path, files: Iterable[str], *, wait_s: float = 600.0, flag: str = "--out",
                 written_before_ns: int | None = None, claim: bool = True) -> None:
        self.path = Path(path)
        self.claim = claim
        self.written_before_ns = written_before_ns
        self.files = tuple(files)
        self.wait_s = wait_s
        self.flag = flag
        self.run_id = uuid.uuid4().hex
        _OWN_RUNS.add(self.run_id)
        self._fd: int | None = None
        self._before: dict[str, tuple[int, int, int, int] | None] = {}

    def __enter__(self) -> OutDir:
        check_out_dir(self.path, flag=self.flag)
        self._fd = self._lock()
        try:
            with protected():
                self.clear()
                if self.claim:
                    self._check_claim()
                self._before = {name: _identity(self.path / name) for name in self.files}
                if self.claim:
                    WRITE_OBSERVERS.append(self._observe)
        except BaseException:
            self._unlock()
            raise
        return self

    def _observe(self, target: Path, digest: str) -> None:
        """A file about to take its name in this folder (:data:`basis.atomic.WRITE_OBSERVERS`): one of this
        command's is listed as Firetwin's first, so that a run killed the moment after (SIGKILL, power loss)
        leaves a file the next run recognises and removes, not one that counts as the user's forever."""
        if target.name not in self.files or self._fd is None:
            return
        try:
            if not os.path.samefile(target.parent, self.path):
                return
        except OSError:
            return
        manifest = read_manifest(self.path)
        manifest["files"][target.name] = {"sha256": digest, "run_id": self.run_id, "written_ns": time.time_ns()}
        self._write_manifest(manifest)

    def _lock(self) -> int:
        fd = os.open(self.path / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
        deadline = time.monotonic() + self.wait_s
        told = False
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return fd
            except OSError as error:
                if error.errno not in (errno.EAGAIN, errno.EACCES):
                    os.close(fd)
                    raise
                if time.monotonic() > deadline:
                    os.close(fd)
                    raise ConfigError(f"{self.flag}: {self.path} is busy: another firetwin run is writing into it") from None
                if not told:
                    print(f"firetwin: waiting for another run writing into {self.path}", file=sys.stderr)
                    told = True
                time.sleep(0.1)

    def _check_claim(self) -> None:
        """ConfigError when a file this command writes is there as an input of the invocation, a link or a
        non-regular file: it would be written over (a regular file of the user's is replaced only by a successful
        run's report; a failure report never replaces one, :meth:`may_replace`)."""
        for name in self.files:
            target = self.path / name
            if not os.path.lexists(target):
                continue
            if is_input(target):
                raise ConfigError(f"{self.flag}: {target} is an input of this command and would be written over: "
                                  f"choose another {self.flag} folder")
            if target.is_symlink() or not target.is_file():
                raise ConfigError(f"{self.flag}: {target} is a link or not a regular file, where this command writes "
                                  f"its {name}: move it away or choose another {self.flag} folder")

    def may_replace(self, name: str) -> bool:
        """Whether this command may write ``name`` here when its run failed: absent, Firetwin's (unchanged), or
        written by this run. A failure report never replaces the user's own file of that name."""
        target = self.path / name
        if not os.path.lexists(target) or _identity(target) != self._before.get(name):
            return True
        return owned_by_firetwin(self.path, name)

    def clear(self) -> None:
        """Remove this command's report files that Firetwin wrote (a failed run must not leave a stale one).

        Files the manifest does not list, or whose content changed since Firetwin wrote them, stay.
        """
        manifest = read_manifest(self.path)
        removed = []
        for name in self.files:
            entry = manifest["files"].get(name) or {}
            written_ns = entry.get("written_ns", 0) if isinstance(entry.get("written_ns", 0), int) else 0
            later = self.written_before_ns is not None and written_ns >= self.written_before_ns
            if later and entry.get("run_id") not in _OWN_RUNS:  # another run's, finished while this one waited
                continue
            if owned_by_firetwin(self.path, name, manifest):
                with contextlib.suppress(FileNotFoundError):
                    (self.path / name).unlink()
                removed.append(name)
        if removed:
            for name in removed:
                manifest["files"].pop(name, None)
            self._write_manifest(manifest)

    def record(self) -> list[str]:
        """Add the files written since entry to the manifest (called on exit, success or failure); when this run
        wrote any, remove the other Firetwin files of ``files`` (the folder then holds one run's set)."""
        written = [name for name in self.files
                   if _identity(self.path / name) is not None and _identity(self.path / name) != self._before.get(name)]
        if not written:
            return []
        manifest = read_manifest(self.path)
        for name in self.files:  # a set of this run's only: the Firetwin files it did not write go (e.g. a report
            # of a run that ended while this one waited, kept on entry in case this one failed before writing)
            if name not in written and owned_by_firetwin(self.path, name, manifest):
                with contextlib.suppress(FileNotFoundError):
                    (self.path / name).unlink()
                manifest["files"].pop(name, None)
        for name in written:
            digest = _digest(self.path / name)
            if digest is not None:
                manifest["files"][name] = {"sha256": digest, "size": (self.path / name).stat().st_size,
                                           "run_id": self.run_id, "written_ns": time.time_ns()}
        self._write_manifest(manifest)
        return written

    def _write_manifest(self, manifest: dict[str, Any]) -> None:
        manifest = {"schema": MANIFEST_SCHEMA, "run_id": self.run_id, "files": manifest.get("files", {})}
        with contextlib.suppress(OSError):
            if manifest["files"]:
                write_atomic(self.path / MANIFEST_NAME, json.dumps(manifest, indent=2, sort_keys=True) + "\n")
            else:
                (self.path / MANIFEST_NAME).unlink(missing_ok=True)

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None) -> None:
        with contextlib.suppress(ValueError):
            WRITE_OBSERVERS.remove(self._observe)
        try:
            with protected():
                if self._fd is not None:
                    self.record()
        finally:
            self._unlock()

    def _unlock(self) -> None:
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None


def clear_stale(path: Path, files: Iterable[str], *, written_before_ns: int | None = None, wait_s: float = 30.0) -> None:
    """Remove the Firetwin-written report files of a folder named by a failed invocation (under the folder's lock;
    quiet if the folder is not usable, since the invocation failed already). Never creates the folder; with
    ``written_before_ns`` only the files written before that time (before the invocation started) go."""
    try:
        if not str(path).strip() or not path.is_dir():
            return
    except OSError:  # e.g. a name too long for the file system: nothing of Firetwin's can be there
        return
    manifest = read_manifest(path)
    if not any(name in manifest["files"] for name in files):
        return
    with contextlib.suppress(OSError, ConfigError):
        with OutDir(path, files, wait_s=wait_s, written_before_ns=written_before_ns, claim=False):
            pass
