"""The process tree under a test's child process, read from /proc (Linux)."""
from __future__ import annotations

from pathlib import Path


def pool_workers(pid: int) -> list[int]:
    """The pool's worker processes of process ``pid``: the children of its fork server (``forkserver``, the
    executor's start method on Linux), or its own spawned children (``spawn_main``)."""
    parent: dict[int, int] = {}
    command: dict[int, bytes] = {}
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit():
                parent[int(entry.name)] = int((entry / "stat").read_text().split(")")[-1].split()[1])
                command[int(entry.name)] = (entry / "cmdline").read_bytes()
        except OSError:
            continue
    servers = {p for p, pp in parent.items() if pp == pid and b"forkserver" in command.get(p, b"")}
    return [p for p, pp in parent.items() if pp in servers or (pp == pid and b"spawn_main" in command.get(p, b""))]
